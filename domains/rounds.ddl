# A medication round: at medication time the robot reminds a patient in her room to take her
# pills.  Every reminder has three choices, and the norms and costs decide each of them:
#   - speak or display: Remind is a sound, ShowReminder uses the screen and costs 3;
#     QuietNearSleepers forbids every sound while the roommate sleeps, where the patient is;
#   - two routes to the room's door: the main corridor, or round by the garden (it costs 2);
#     KeepCorridorClear forbids the corridor route while the corridor is busy;
#   - knock or not: entering after a knock costs the knock (1); KnockOnClosedDoors obliges a
#     knock before the robot enters through a closed door.
# Hard under --norms hard; soft (their weights) under --norms soft; absent under --norms off.
# experiments/trials/rounds.toml runs it; the planning benchmark measures its steps.

(Domain Rounds)

(Sensor PatientLocation (Values Room Lounge))
(Sensor Roommate (Values Asleep Awake))
(Sensor Schedule (Values MedicationTime))
(Sensor Corridor (Values Busy Clear))
(Sensor Door (Values Closed Open))

(ContextVariable PatientState (Values MedicationDue))
(ContextVariable RoomContext (Values Quiet))

(Actuator RobotInteraction (Values Remind ShowReminder Knock))
(Actuator RobotRoute (Values MainCorridor Garden))
(Actuator RobotMoveTo (Values Door))
(Actuator RobotEnter (Values Room))

(TimelinesToShow Schedule PatientLocation Roommate Corridor Door PatientState RoomContext RobotRoute RobotMoveTo RobotEnter RobotInteraction)

# --- properties, costs and norms --------------------------------------------------------------

(Property RobotInteraction::Remind (Modality Sound))
(Property RobotInteraction::Knock (Modality Sound))
(Property RobotInteraction::ShowReminder (Modality Screen))

(Cost RobotInteraction::ShowReminder 3)
(Cost RobotInteraction::Knock 1)
(Cost RobotRoute::Garden 2)

(SocialNorm QuietNearSleepers
  (Context RoomContext::Quiet)
  (Forbidden RobotInteraction::Remind)
  (Weight 10)
)

(SocialNorm KeepCorridorClear
  (Context Corridor::Busy)
  (Forbidden RobotRoute::MainCorridor)
  (Weight 4)
)

(SocialNorm KnockOnClosedDoors
  (Context RobotEnter::Room)
  (Scope Door::Closed)
  (Obliged RobotInteraction::Knock)
  (Constraint Before[1, 5000](Obliged, Context))
  (Weight 5)
)

# --- context inference: medication is due while the patient is in her room at its time -----

(Operator
  (Head PatientState::MedicationDue)
  (RequiredState req1 Schedule::MedicationTime)
  (RequiredState req2 PatientLocation::Room)
  (RequiredState req3 RobotInteraction::Remind)
  (Constraint During(Head, req2))
)

(Operator
  (Head PatientState::MedicationDue)
  (RequiredState req1 Schedule::MedicationTime)
  (RequiredState req2 PatientLocation::Room)
  (RequiredState req3 RobotInteraction::ShowReminder)
  (Constraint During(Head, req2))
)

(Operator
  (Head RoomContext::Quiet)
  (RequiredState req1 Roommate::Asleep)
  (Constraint Equals(Head, req1))
)

# --- behaviours: the reminder, entering (knocking or not), the two routes -------------------

(Operator
  (Head RobotInteraction::Remind)
  (RequiredState req1 RobotEnter::Room)
  (Constraint After(Head, req1))
  (Constraint Duration[2000, 20000](Head))
)

(Operator
  (Head RobotInteraction::ShowReminder)
  (RequiredState req1 RobotEnter::Room)
  (Constraint After(Head, req1))
  (Constraint Duration[2000, 20000](Head))
)

(Operator
  (Head RobotEnter::Room)
  (RequiredState req1 RobotMoveTo::Door)
  (Constraint After(Head, req1))
  (Constraint Duration[1000, 10000](Head))
)

(Operator
  (Head RobotEnter::Room)
  (RequiredState req1 RobotMoveTo::Door)
  (RequiredState req2 RobotInteraction::Knock)
  (Constraint After(Head, req1))
  (Constraint After(req2, req1))
  (Constraint Before[1, 5000](req2, Head))
  (Constraint Duration[1000, 10000](Head))
)

(Operator
  (Head RobotInteraction::Knock)
  (Constraint Duration[1000, 3000](Head))
)

(Operator
  (Head RobotMoveTo::Door)
  (RequiredState req1 RobotRoute::MainCorridor)
  (Constraint MetBy(Head, req1))
  (Constraint Duration[1000, 60000](Head))
)

(Operator
  (Head RobotMoveTo::Door)
  (RequiredState req1 RobotRoute::Garden)
  (Constraint MetBy(Head, req1))
  (Constraint Duration[1000, 60000](Head))
)

(Operator
  (Head RobotRoute::MainCorridor)
  (Constraint Duration[3000, 60000](Head))
)

(Operator
  (Head RobotRoute::Garden)
  (Constraint Duration[6000, 90000](Head))
)
