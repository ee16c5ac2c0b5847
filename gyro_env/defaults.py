"""The package's defaults in one place: the time steps, the wave synthesis, the statistics'
start and the submergence -- and why environments and whole runs differ.

Environments (``MonopileCMG-v1``, ``-v0``, ``MonopileCMG3D-v0``) run many short episodes
(300 s) for learning and evaluation; whole runs (:func:`gyro_env.runs.simulation.run_batch`,
:func:`gyro_env.runs.simulation3d.run3d_batch`, the thesis sweep, the 3-D study) are long records
(600 s to 3 h) for statistics. Two settings differ, on purpose:

* **Wave components**: :data:`ENV_COMPONENTS` (100) in the envs, :data:`RUN_COMPONENTS`
  (200) in whole runs. The strip kinematics cost grows with the components and is the
  largest part of a control step, so the envs take half; a 300 s episode sees ~40 wave
  periods, and each component sits at a random frequency inside its equal-energy bin (no
  common period, :func:`gyro_env.sea.waves.irregular_waves`). A 3-hour record samples the
  spectrum's tails and its MPM more finely with twice the components (the thesis' 3-hour
  statistics).
* **The ramp** (raised-cosine build-up of the waves): :data:`ENV_RAMP_S` (20 s) in the
  envs, so that most of a short episode is in the full sea; :data:`RUN_RAMP_S` (50 s) in
  whole runs, a gentler start that leaves the ~1 Hz heave mode unexcited before a long
  record. Statistics leave out twice the ramp: :data:`ENV_MPM_SKIP_S` (40 s) and
  :data:`RUN_MPM_SKIP_S` (100 s).

The rest is the same everywhere: RK4 steps of :data:`DT_S` (0.05 s), a control step of
:data:`CONTROL_DT_S` (0.1 s, every step count is derived from it), the thesis' tuning
submergence :data:`SUBMERGENCE_M` (15 m).
"""

from __future__ import annotations

__all__ = ["DT_S", "CONTROL_DT_S", "ENV_COMPONENTS", "RUN_COMPONENTS", "ENV_RAMP_S",
           "RUN_RAMP_S", "ENV_MPM_SKIP_S", "RUN_MPM_SKIP_S", "SUBMERGENCE_M"]

DT_S = 0.05                   #: RK4 step, s
CONTROL_DT_S = 0.1            #: control step (the action held over it), s
ENV_COMPONENTS = 100          #: wave components of an environment's episode
RUN_COMPONENTS = 200          #: wave components of a whole run
ENV_RAMP_S = 20.0             #: the waves' build-up in an environment, s
RUN_RAMP_S = 50.0             #: the waves' build-up in a whole run, s
ENV_MPM_SKIP_S = 2 * ENV_RAMP_S   #: an episode's statistics start here, s
RUN_MPM_SKIP_S = 2 * RUN_RAMP_S   #: a whole run's statistics start here, s
SUBMERGENCE_M = 15.0          #: the thesis' tuning case, m
MAX_TORQUE_NM = 4e5           #: the action's scale: gimbal torque at action 1, N m (enough to
                              #: hold any gimbal rate against the gyroscopic reaction)
