# How far one joint may stray from its setpoint, in each of its derivatives.
# Two values have a meaning of their own:
#   0  no tolerance given here: the server's default applies
#  -1  the tolerance is lifted: the joint is not checked, even if there is a default

string name
float64 position      # rad for a revolute joint, m for a prismatic one
float64 velocity      # rad/s or m/s
float64 acceleration  # rad/s^2 or m/s^2
