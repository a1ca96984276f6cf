"""hdd_sim_ros.core.airbearing.design: what a slider is and where it flies.

Modules
-------
:mod:`.polygon`
    Polygon helpers (area, containment, distances, self-intersection) for rail outlines.
:mod:`.geometry`
    :class:`~.geometry.SliderGeometry`: rails at etch depths or sloped planes, wall profiles,
    taper, crown/camber/twist, TFC protrusion; the recess and gap at any point.
:mod:`.conditions`
    Air properties and operating conditions (speed, radius, skew, load, ambient).
:mod:`.slider_file`
    The YAML design format: :class:`~.slider_file.SliderCase` in and out, with validation.
:mod:`.cml_import`
    CML Air ``rail.dat`` + ``run.dat`` pairs read into a SliderCase.
"""
