# The hospital domain of "Too Cool for School - Adding Social Constraints in Human Aware
# Planning" (section 3.2.1), with the social norms made first-class (the paper's section 5
# future work: general, switchable, soft norms).  The story and the variables are those of
# hospital.ddl; the operators no longer carry SocialContext requirements.  Instead:
#   - Property says which behaviours are sounds and which use the screen;
#   - Cost says that displaying is less preferred than speaking when both are allowed;
#   - QuietNearSleepers forbids every sound while the other child sleeps, where the child the
#     robot talks to is (the bedroom): hard under --norms hard, soft (weight 10) under
#     --norms soft, absent under --norms off;
#   - WelcomeAtSchool obliges the robot to welcome the child while he is in the school (the
#     welcome InTheSchool asks for must come during it).  Welcome is a sound too, allowed there
#     because nobody sleeps in the schoolroom (QuietNearSleepers' Scope is the bedroom).

(Domain HospitalNorms)

(Sensor ChildLocation (Values Bedroom Corridor School))
(Sensor OtherChild (Values Sleeping None))

(ContextVariable ChildState (Values SkippingSchool Engaged InTheSchool))
(ContextVariable SocialContext (Values Silent NoContext))

(Actuator RobotInteraction (Values FollowMe DisplayFollowMe Welcome))
(Actuator RobotMoveTo (Values School Bedroom))
(Actuator EscortTo (Values School))

(TimelinesToShow ChildLocation OtherChild ChildState SocialContext RobotMoveTo RobotInteraction EscortTo)

# --- properties, costs and norms (smtplan's DDL extension) ----------------------------------

(Property RobotInteraction::FollowMe (Modality Sound))
(Property RobotInteraction::Welcome (Modality Sound))
(Property RobotInteraction::DisplayFollowMe (Modality Screen))

(Cost RobotInteraction::DisplayFollowMe 3)

(SocialNorm QuietNearSleepers
  (Context SocialContext::Silent)
  (Scope ChildLocation::Bedroom)
  (Forbidden (Modality Sound))
  (Weight 10)
)

(SocialNorm WelcomeAtSchool
  (Context ChildState::InTheSchool)
  (Obliged RobotInteraction::Welcome)
  (Constraint During(Obliged, Context))
)

# --- context inference (as in hospital.ddl) ----------------------------------------------------

# SkippingSchool posts the interaction goal; either behaviour will do, the norms and costs
# decide which (in hospital.ddl the operators' requirements decide).
(Operator
  (Head ChildState::SkippingSchool)
  (RequiredState req1 ChildLocation::Bedroom)
  (RequiredState req2 RobotInteraction::FollowMe)
  (Constraint Finishes(Head, req1))
)

(Operator
  (Head ChildState::SkippingSchool)
  (RequiredState req1 ChildLocation::Bedroom)
  (RequiredState req2 RobotInteraction::DisplayFollowMe)
  (Constraint Finishes(Head, req1))
)

(Operator
  (Head ChildState::Engaged)
  (RequiredState req1 ChildLocation::Corridor)
  (RequiredState req2 EscortTo::School)
  (Constraint Finishes(Head, req1))
)

(Operator
  (Head ChildState::InTheSchool)
  (RequiredState req1 ChildLocation::School)
  (RequiredState req2 RobotInteraction::Welcome)
  (Constraint Finishes(Head, req1))
)

(Operator
  (Head SocialContext::Silent)
  (RequiredState req1 OtherChild::Sleeping)
  (Constraint Finishes(Head, req1))
)

(Operator
  (Head SocialContext::NoContext)
  (RequiredState req1 OtherChild::None)
  (Constraint Finishes(Head, req1))
)

# --- behaviours: no SocialContext requirements ---------------------------------------------

(Operator
  (Head RobotInteraction::FollowMe)
  (RequiredState req1 RobotMoveTo::Bedroom)
  (RequiredState req2 ChildState::SkippingSchool)
  (Constraint After(Head, req1))
  (Constraint Duration[1500, INF](req1))
  (Constraint Duration[2000, 20000](Head))
)

(Operator
  (Head RobotInteraction::DisplayFollowMe)
  (RequiredState req1 RobotMoveTo::Bedroom)
  (RequiredState req2 ChildState::SkippingSchool)
  (Constraint After(Head, req1))
  (Constraint Duration[1500, INF](req1))
  (Constraint Duration[2000, 20000](Head))
)

(Operator
  (Head RobotInteraction::Welcome)
  (RequiredState req1 ChildState::InTheSchool)
  (Constraint Duration[1000, 20000](Head))
)

(Operator
  (Head EscortTo::School)
  (RequiredState req1 ChildState::Engaged)
  (Constraint Duration[3000, 180000](Head))
)

(Operator
  (Head RobotMoveTo::Bedroom)
  (Constraint Duration[1500, 120000](Head))
)

(Operator
  (Head RobotMoveTo::School)
  (Constraint Duration[1500, 120000](Head))
)
