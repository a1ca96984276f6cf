"""hdd_sim_ros.core.structure: the multi-body drive structure of reference chapter 2.

Workflow
--------
1. Build each part as a :class:`~.component.Component` (mass, damping, stiffness, DOF
   names, node coordinates, named interfaces):

   * the spinning disk from 16-DOF annular plate elements (:mod:`.disk_element`,
     :mod:`.disk`; its modes with labels in :mod:`.disk_modes`);
   * the hub, housing, base plate, pivot shaft and sleeve and the head actuator assembly
     from parametric FE models (:mod:`.parts`: :mod:`.parts_spindle`, :mod:`.parts_base`,
     :mod:`.parts_pivot`, :mod:`.parts_actuator`, built with :mod:`.parts_builder` from
     :mod:`.frame_element` and :mod:`.plate_element`), or from reduced matrices an FE tool
     exported (:mod:`.exported_part`).
2. Guyan-reduce the large parts onto Shah-Raymund masters, always keeping interface and
   bearing DOFs (:mod:`.guyan`).
3. Tie parts at their interfaces (:mod:`.ties`), couple rotating to stationary parts through
   the FDB and the pivot ball bearings (:mod:`.bearings`, eqs. 2.18, 2.22, 2.38-2.47) and
   assemble (:mod:`.assembly`, eqs. 2.28-2.48); :mod:`.drive` does all of this from a drive
   YAML for the models I-IV of section 3.3.1.
4. Advance in time with :mod:`hdd_sim_ros.core.integrate.newmark`, the HGA's dimple and
   limiter contact solved each step by :mod:`hdd_sim_ros.core.contact.hga_contact`
   (optional); labelled modes of the assembly in :mod:`.modes`.

Simpler structures: :mod:`.structural_model` (M, C, K, r and DOF names; loaders for .npz
and Matrix Market matrices exported from an FE tool) and :mod:`.lumped_model` (the few-DOF
lumped drive of the default scenario). The air bearing never enters here: the linear
stand-in and the nonlinear coupling live in :mod:`hdd_sim_ros.core.coupled`.
"""
