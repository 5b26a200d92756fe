# An office floor: Anna works in the meeting room, and while she is in a meeting the robot
# brings her a coffee from the kitchen.  Coming into a room where somebody works without
# knocking first would disturb her: knocking before entering is a first-class norm, hard under
# --norms hard, soft (weight 5) under --norms soft, absent under --norms off.
#   - Knock is done from the door (the robot drives to the place in front of it first);
#   - KnockBeforeEntering obliges a knock that ends at most 5 s before the robot starts to go
#     into the meeting room, so that it is still heard as announcing it;
#   - knocking costs 1, so the robot knocks only where a norm asks it to.
# The simulated world is domains/office_world.toml (experiments/trials/office.toml runs it).

(Domain Office)

(Sensor AnnaLocation (Values MeetingRoom Corridor Kitchen))
(Sensor AnnaState (Values Focused Disturbed))

(ContextVariable Meeting (Values InProgress))

(Actuator RobotMoveTo (Values Door MeetingRoom))
(Actuator RobotInteraction (Values Knock ServeCoffee))

(TimelinesToShow AnnaLocation AnnaState Meeting RobotMoveTo RobotInteraction)

# --- properties, costs and norms ----------------------------------------------------------

(Property RobotInteraction::Knock (Modality Sound))
(Property RobotInteraction::ServeCoffee (Modality Screen))

(Cost RobotInteraction::Knock 1)

(SocialNorm KnockBeforeEntering
  (Context RobotMoveTo::MeetingRoom)
  (Obliged RobotInteraction::Knock)
  (Constraint Before[1, 5000](Obliged, Context))
  (Weight 5)
)

# --- context inference: a meeting is going on while Anna is in the meeting room ------------

(Operator
  (Head Meeting::InProgress)
  (RequiredState req1 AnnaLocation::MeetingRoom)
  (RequiredState req2 RobotInteraction::ServeCoffee)
  (Constraint Finishes(Head, req1))
)

# --- behaviours ------------------------------------------------------------------------------

(Operator
  (Head RobotInteraction::ServeCoffee)
  (RequiredState req1 RobotMoveTo::MeetingRoom)
  (Constraint After(Head, req1))
  (Constraint Duration[2000, 20000](Head))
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

(Operator
  (Head RobotMoveTo::MeetingRoom)
  (Constraint Duration[1500, 120000](Head))
)
