"""Integer codes shared by the compiled kernels and the Python layer.

The kernels are class-free, so outcomes, event kinds, failure reasons and
integrator choices cross the boundary as small integers. ``pogo.result`` maps
them to enums; a test keeps the two in step.
"""

# Outcomes of a run (MODEL.md, "Termination"), plus the two a sweep records.
SURVIVED = 0
FELL_BACK = 1
TRIPPED = 2
COLLAPSED = 3
INVALID = 4
ERROR = 5

# Event kinds. A terminal event carries the outcome code offset by TERMINAL.
TOUCHDOWN = 0
LIFTOFF = 1
APEX = 2
TERMINAL = 10

# Why a run could not be resolved (outcome ERROR).
NO_FAILURE = 0
STEP_UNDERFLOW = 1
TOO_MANY_STEPS = 2
ROOT_NOT_CONVERGED = 3
TOO_MANY_EVENTS = 4
NON_FINITE_STATE = 5

# Why a touchdown ended the run at once (extra detail for TRIPPED and FELL_BACK).
DETAIL_NONE = 0
DETAIL_LEG_EXTENDING_AT_TOUCHDOWN = 1
DETAIL_AT_TOUCHDOWN = 2
DETAIL_BACKWARD_OVER_FOOT = 3
DETAIL_LIFTOFF_DESCENDING = 4

# Integrators.
METHOD_RKN86 = 0
METHOD_RKN1210 = 1
METHOD_EULER = 2
METHOD_RK4 = 3

# Columns of an event record and of a trajectory sample.
EVENT_COLUMNS = (
    "kind", "t", "x", "y", "xdot", "ydot", "leg_length", "theta", "leg_rate", "thetadot",
)
SAMPLE_COLUMNS = (
    "t", "x", "y", "xdot", "ydot", "leg_length", "theta", "leg_rate", "thetadot",
    "foot_x", "stance",
)
# Columns of a run's summary, as the kernels return it.
SUMMARY_COLUMNS = (
    "outcome", "detail", "failure", "time", "hops", "distance", "energy_error", "steps",
    "rejected_steps", "x", "y", "xdot", "ydot", "leg_length", "theta", "leg_rate", "thetadot",
)
S_OUTCOME, S_DETAIL, S_FAILURE, S_TIME, S_HOPS, S_DISTANCE, S_ENERGY_ERROR, S_STEPS = range(8)
S_REJECTED, S_FINAL = 8, 9
N_SUMMARY = len(SUMMARY_COLUMNS)
N_EVENT_COLUMNS = len(EVENT_COLUMNS)
N_SAMPLE_COLUMNS = len(SAMPLE_COLUMNS)
