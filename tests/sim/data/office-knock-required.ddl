# The office domain with the knock written into the entering operator, as the paper writes its
# norms (a requirement, the same under every norm mode): the robot always knocks first.  The
# closed-loop tests use it to check the world's side of knocking whatever the planner makes of
# first-class obligations.

(Domain OfficeKnockRequired)

(Sensor AnnaLocation (Values MeetingRoom Corridor Kitchen))
(Sensor AnnaState (Values Focused Disturbed))
(ContextVariable Meeting (Values InProgress))
(Actuator RobotMoveTo (Values Door MeetingRoom))
(Actuator RobotInteraction (Values Knock ServeCoffee))

(Operator
  (Head Meeting::InProgress)
  (RequiredState req1 AnnaLocation::MeetingRoom)
  (RequiredState req2 RobotInteraction::ServeCoffee)
  (Constraint Finishes(Head, req1))
)

(Operator
  (Head RobotInteraction::ServeCoffee)
  (RequiredState req1 RobotMoveTo::MeetingRoom)
  (Constraint After(Head, req1))
  (Constraint Duration[2000, 20000](Head))
)

(Operator
  (Head RobotMoveTo::MeetingRoom)
  (RequiredState req1 RobotInteraction::Knock)
  (Constraint Before[1, 5000](req1, Head))
  (Constraint Duration[1500, 120000](Head))
)

(Operator
  (Head RobotInteraction::Knock)
  (RequiredState req1 RobotMoveTo::Door)
  (Constraint After(Head, req1))
  (Constraint Duration[1000, 5000](Head))
)

(Operator
  (Head RobotMoveTo::Door)
  (Constraint Duration[1500, 120000](Head))
)
