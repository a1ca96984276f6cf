"""hdd_sim_ros.core.airbearing.reynolds: the discretised generalized Reynolds equation.

Workflow
--------
1. Grid the slider (:mod:`.grid`: uniform or graded nested grids) and integrate the gap over
   the control-volume faces exactly (:mod:`.face_integrals`) into face coefficients
   (:mod:`.face_coefficients`: H^3 and Couette sums, smooth or over a bit pattern).
2. The disk's surface velocity over the slider (:mod:`.disk_velocity`) and the slip flow
   factor (:mod:`.flow_factor`: continuum, first/second-order slip, Fukui-Kaneko).
3. Residual and exact sparse Jacobian of the steady equation, Newton solve
   (:mod:`.equation`, dissertation eq. 2.24); its squeeze term in time, BDF2
   (:mod:`.transient`), on the floored gap at and past contact (:mod:`.gap_floor`); a
   step that cannot be taken raises :class:`.transient.FilmStepFailed`.
   Or on a local adaptive mesh (:mod:`.local_mesh`: cells halved where a criterion flags
   them, 2:1 balanced; :mod:`.local_assembly`: the same face fluxes on its cells, flux
   matching at the level boundaries, the same Newton and sparse LU; :mod:`.cut_faces`: the
   faces an oblique rail edge cuts, from the local solution with the step's jump conditions).
4. Interfacial forces of the gap (:mod:`.interface_forces`: intermolecular, electrostatic,
   asperity contact, eqs. 2.25-2.27; the stiff default contact law below the floor).
"""
