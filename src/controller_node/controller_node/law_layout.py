"""The layout shared by the control laws and everything that calls them: command modes,
law ids, measurement columns, law memory and gains (no numba: the CLI and the law spec
parser read it without loading the compiler).

Measurement layout
------------------
``meas`` has shape ``(n_corners, N_MEAS)``; its columns are the per-corner fields of
``suspension_interfaces/msg/VehicleState`` (``MEAS_FIELDS`` gives the field names in column order).

Gains layout
------------
Every semi-active law keeps ``c_min`` at ``gains[G_C_MIN]`` and ``c_max`` at ``gains[G_C_MAX]``
(N s/m); the law's own gains follow. ``N_GAINS[law_id]`` is the length a law needs; the named
index constants below give every position. The ideal sky-hook (mode 2) has no damper range.
"""

# --- command modes (same values as DamperCommand.MODE_*) ---------------------------------------
MODE_PASSIVE = 0
MODE_COEFFICIENT = 1
MODE_FORCE = 2

# --- law ids ------------------------------------------------------------------------------------
PASSIVE = 0
SKYHOOK_IDEAL = 1
SKYHOOK_DUAL = 2
SKYHOOK_ONOFF = 3
SKYHOOK_CONTINUOUS = 4
GROUNDHOOK = 5
HYBRID = 6
ADD = 7
SH_ADD = 8
PID = 9
N_LAWS = 10

# --- measurement columns (VehicleState per-corner fields) --------------------------------------
BODY_Z = 0  # body displacement above the corner, m
BODY_VZ = 1  # body velocity, m/s
BODY_AZ = 2  # body acceleration, m/s^2
WHEEL_Z = 3  # wheel displacement, m
WHEEL_VZ = 4  # wheel velocity, m/s
TRAVEL = 5  # suspension travel body - wheel, m (negative in compression)
TRAVEL_RATE = 6  # its rate, m/s
ROAD_Z = 7  # road height under the wheel, m
ROAD_VZ = 8  # rate of the road height under the wheel, m/s
N_MEAS = 9
#: VehicleState field for every measurement column, in column order.
MEAS_FIELDS = (
    "body_z_m",
    "body_vz_mps",
    "body_az_mps2",
    "wheel_z_m",
    "wheel_vz_mps",
    "travel_m",
    "travel_rate_mps",
    "road_z_m",
    "road_vz_mps",
)

# --- memory (law state) -------------------------------------------------------------------------
N_MEMORY = 4
PID_MEM_INTEGRAL = 0  # integral of the error, m s (displacement) or m (velocity)
PID_MEM_DEMAND = 1  # last demanded body force, N (diagnostic)
PID_MEM_SATURATED = 2  # 1.0 when the last demand could not be realised, else 0.0

# --- gains ------------------------------------------------------------------------------------
G_C_MIN = 0  # lowest coefficient the law commands, N s/m
G_C_MAX = 1  # highest coefficient the law commands, N s/m
# skyhook-ideal (mode 2, no damper range)
IDEAL_CSKY = 0  # sky-hook coefficient, N s/m
IDEAL_C2 = 1  # passive suspension coefficient, N s/m
IDEAL_CG = 2  # ground-hook coefficient (wheel relative to road), N s/m
# skyhook-dual: c21 and c22 take the places of c_min and c_max
DUAL_C21 = 0
DUAL_C22 = 1
DUAL_CSKY = 2
DUAL_C2 = 3
DUAL_CG = 4
# skyhook-continuous
SKY_CSKY = 2
# hybrid
HYBRID_ALPHA = 2  # sky-hook share, 0..1
HYBRID_CSKY = 3
HYBRID_CG = 4  # ground-hook coefficient (absolute wheel velocity), N s/m
# sh-add
SHADD_ALPHA_RADPS = 2  # SH / ADD cross-over frequency, rad/s
# pid
PID_KP = 2
PID_KI = 3
PID_KD = 4
PID_SIGNAL = 5  # PID_SIGNAL_DISPLACEMENT or PID_SIGNAL_VELOCITY
PID_SIGNAL_DISPLACEMENT = 0
PID_SIGNAL_VELOCITY = 1

#: Length of the gains array of every law, indexed by law id.
N_GAINS = (0, 3, 5, 2, 3, 2, 5, 2, 3, 6)
