"""Performance bounds of a stabiliser on this vehicle (issue 25, item 1; ``docs/explanation/bounds.md``).

- :func:`preview_bound`: the perfect-preview constrained optimum (a convex QP, OSQP) of the
  fins against the OFF run's disturbance; no causal law can beat it.
- :func:`causal_bound`: the H2/LQG optimum with the preset's sensor noise, the servo and a
  disturbance model identified on OFF runs of other seeds.

Both take a :class:`~auv_sil.sim.scenario.Scenario` (condition and seed) and return a
:class:`BoundResult`. Pure numpy/scipy/osqp, no rclpy.
"""
from auv_sil.bounds.causal import CausalParams, causal_bound
from auv_sil.bounds.disturbance import BoundsError, OffRun, off_run
from auv_sil.bounds.preview import PreviewParams, preview_bound, replay
from auv_sil.bounds.result import BoundResult

__all__ = ['BoundResult', 'BoundsError', 'CausalParams', 'OffRun', 'PreviewParams', 'causal_bound',
           'off_run', 'preview_bound', 'replay']
