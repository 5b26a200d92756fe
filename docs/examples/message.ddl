# A robot delivers a message to whoever sits at a desk: it announces it (a sound) or shows a
# note on its screen (which costs 3).  A norm asks for quiet while the phone rings.  Under hard
# norms the robot shows the note; under soft norms it announces when the norm weighs less than
# the note costs and shows the note when it weighs more; with norms off it announces.
(Domain Office)
(Sensor Desk (Values Occupied Free))
(Sensor Phone (Values Ringing Silent))
(ContextVariable Visit (Values Due))
(ContextVariable Call (Values OnCall))
(Actuator Robot (Values Announce ShowNote))
(Property Robot::Announce (Modality Sound))
(Property Robot::ShowNote (Modality Screen))
(Cost Robot::ShowNote 3)
(SocialNorm QuietDuringCalls (Context Call::OnCall) (Forbidden (Modality Sound)) (Weight 10))
(Operator (Head Visit::Due) (RequiredState req1 Desk::Occupied)
  (RequiredState req2 Robot::Announce) (Constraint Finishes(Head, req1)))
(Operator (Head Visit::Due) (RequiredState req1 Desk::Occupied)
  (RequiredState req2 Robot::ShowNote) (Constraint Finishes(Head, req1)))
(Operator (Head Call::OnCall) (RequiredState req1 Phone::Ringing)
  (Constraint Finishes(Head, req1)))
(SimpleOperator (Head Robot::Announce) (Constraint Duration[2000, 10000](Head)))
(SimpleOperator (Head Robot::ShowNote) (Constraint Duration[2000, 10000](Head)))
