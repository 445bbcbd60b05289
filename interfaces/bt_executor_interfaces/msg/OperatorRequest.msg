# What the bt_executor asks a person to do, on ~/operator_request (e.g.
# /tb09/bt_executor/operator_request), latched (transient local, depth 1): a late
# subscriber gets the newest. While a request is open the robot is stopped (zero
# velocity, the arm held) and waits for an answer through ~/answer_operator
# (bt_executor_interfaces/srv/AnswerOperator) or `bt_operator answer`.

# The request's number, from 1 up within one node; 0 with pending false: nothing is
# open (the last request was answered).
uint32 id
bool pending
# What happened: KIND_* below.
string KIND_FALLEN=fallen
string KIND_NOT_FOUND=not_found
string KIND_SLIPPING=slipping
string kind
# What the person is asked to do, in words ("stand the pink tube upright").
string what
# Where, in words ("last seen at x 1.20, y -0.40 m (odom), 0.8 m from the robot").
string where
# The tube's last sighting in the odometry frame (NaN: never seen), metres.
float64 x
float64 y
# The planned action and the tree's step that asked ("pink to tag 3", "Grasp the pink tube").
string action
string step
# The answers taken: done (retry the step), skip (skip the action), abort (fail the mission).
string[] answers
