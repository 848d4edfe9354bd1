"""Stability of the walking gait: Floquet multipliers, phase response curve, gait sensitivity norm.

The paper leaves to future work "formal analysis ... of periodic stability of a limit cycle
solution to the dynamics of a combined oscillator and mechanical system" and "phase
resetting curves". This module answers both numerically, for any config, with the generic
core of :mod:`bipedcli.experiments.stability.numerics`.

**The return map.** The gait is a fixed point of the stride map ``P``: the state of the whole
closed loop (robot and CPG) a fixed delay (``section_delay_s``, 50 ms: after the impact,
in smooth single support) after a left heel strike, to the same a stride (two steps) later.
Its coordinates (:func:`coordinates`):

- the physics without the horizontal position (the gait is invariant to it): torso height,
  pitch, the four joint angles, the seven velocities;
- the CPG: each limb phase relative to phi_ref; phi_ref itself where phase resetting is
  off (with it, the reset fixes phi_ref at the heel strike: left out); omega_ref where
  frequency adaptation is on (without it omega_ref is a constant: left out); the amplitude
  r; every DMP's y and z. The limb frequencies equal omega_ref (set at every heel strike)
  and the DMP velocities are outputs (recomputed every step): left out.

Everything else of the state (the solver's warm start, the detector's flags) is that of
the fork's template; the forks are bit-exact (``WalkSimulation.snapshot``).

**Touchdowns between the 1 ms steps.** MuJoCo's contact acts from the first step that finds the
foot in the floor, with its full damping force at once, and the simulation detects the heel
strike (resets phi_ref, measures the step period) at a step too. So the stride map of the plain
simulation is a staircase: a perturbation that moves a touchdown across a grid point changes the
impact's impulse and the detection by a whole step, and a finite difference inside one stair
sees a system that does not exist in continuous time (on the defaults: a multiplier of 4.2 for a
gait that converges; the measured step period, in whole steps, does not move at all). The forks
(:class:`Walker`) therefore predict each touchdown from the foot's distance to the ground and
shorten the step before it, physics and CPG alike, so that every touchdown falls half a step
before a grid point (the plain simulation's mean phase): every fork meets the impact the same
way, the detection follows one step later, and the map is smooth (``unaligned_touchdowns``
counts any touchdown met otherwise). The two eps and the self-check test that.

**Soles.** A foot that is not a sphere (the 7-link's capsule sole) makes and breaks contact at
several points in each stance: heel strike, forefoot slap, heel lift, toe-off. Each is such a
jump met at a grid point, so the forks with soles step one by one and align every contact
point's crossing, either way (``Walker.many_points``; ``unaligned_contacts`` counts the
crossings that could not be). That makes the map smooth only where the contacts are clean: with
MuJoCo's default impedance (``solimp`` 0.9 at zero penetration: a resting point holds most of
its load at the surface) the 7-link's trailing toe chatters at push-off (3-4 contacts made and
broken at nearly no force), the number of chatters changes with a perturbation of 1e-7 and the
map has jumps of 1e-3 below that scale: no fixed point converges and the self-check fails, as it
should. ``configs/biped7.yaml`` therefore sets ``robot.contact_dmin`` 0.01 (soft at first touch:
each sole point lands and lifts once a step), and its reference coupling 5, with which its
period-one gait is stable (with the 5-link's 11.43 it is a saddle, max |lambda| 1.21, and the walk
wanders around it): ``configs/studies/biped7_stability.yaml`` (issue 19).

**Conditions.** As in the sweep: "phase_reset" has phase resetting and frequency adaptation
on, "no_phase_reset" both off, from the same converged gait (the phase-resetting fixed
point, with omega_ref frozen at its value). With an annealed gain (``cpg.anneal``) omega_ref
is frozen in "phase_reset" too; a config that walks without phase resetting gives
"no_phase_reset" its own gait (:func:`converged_gaits`).

Outputs: ``floquet.json`` / ``floquet.png`` (:func:`floquet_stage`), ``prc.parquet`` /
``prc.png`` (:func:`prc_stage`), ``gsn.json`` (:func:`gsn_stage`); :func:`stability_section`
renders them for the report.
"""
