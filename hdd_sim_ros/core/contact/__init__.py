"""hdd_sim_ros.core.contact: the unilateral contact laws of the drive (reference chapter 4, 3.2).

Modules
-------
:mod:`.ramp`
    Disk-ramp contact (none / rigid / deformable; top ramp on the slider's side, bottom on
    the other), solved exactly per step with the two-pass trial/commit scheme of Fig. 4.4.
:mod:`.hga_contact`
    The HGA's dimple (with preload) and limiter as unilateral contacts between load beam and
    slider, solved each step as a 2x2 LCP on top of a Newmark step.
"""
