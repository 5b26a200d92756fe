# The hospital domain of "Too Cool for School - Adding Social Constraints in Human Aware
# Planning", section 3.2.1 ("Planner's Domain Description"), encoded as the paper does: the
# social norm lives in the operators' SocialContext requirements (FollowMe needs NoContext,
# DisplayFollowMe needs Silent).  The operators printed in sections 3.1, 3.2 and 3.2.1 are
# copied as printed; the parts the paper leaves out are completed as its story (section 4.1)
# tells it, each marked "Completion:".

(Domain Hospital)

# Sensors (section 3.2.1).  The value lists are smtplan's extension: readings are checked.
(Sensor ChildLocation (Values Bedroom Corridor School))
(Sensor OtherChild (Values Sleeping None))

# Context variables (section 3.2.1).
(ContextVariable ChildState (Values SkippingSchool Engaged InTheSchool))
(ContextVariable SocialContext (Values Silent NoContext))

# Behaviours (section 3.2.1): the robot's actions, dispatched to the robot.
(Actuator RobotInteraction (Values FollowMe DisplayFollowMe Welcome))
(Actuator RobotMoveTo (Values School Bedroom))
(Actuator EscortTo (Values School))

(TimelinesToShow ChildLocation OtherChild ChildState SocialContext RobotMoveTo RobotInteraction EscortTo)

# --- context inference ---------------------------------------------------------------------

# Section 3.1: SkippingSchool holds while the child is in the bedroom, until the reading ends.
# Completion: section 3.1 ("Proactiveness and goal posting") makes the robot's interaction
# behaviour a requirement of SkippingSchool, so that inferring it posts the goal.  The paper
# does not print which behaviour: trial 1 speaks and trial 2 displays, so SkippingSchool has
# two operators, one per interaction behaviour (alternatives, as meta-CSP writes them: several
# operators with one head).  The planner picks the one whose goal it can plan.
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

# Section 4.1: "ChildState became Engaged ... Since one of preconditions to this inference was
# escorting behavior, it is posted as a goal".
# Completion: Engaged holds while the child is in the corridor (section 3.2.1).
(Operator
  (Head ChildState::Engaged)
  (RequiredState req1 ChildLocation::Corridor)
  (RequiredState req2 EscortTo::School)
  (Constraint Finishes(Head, req1))
)

# Section 4.1: "ChildState became InTheSchool and with the same mechanism planner posts a goal
# - say Welcome".
(Operator
  (Head ChildState::InTheSchool)
  (RequiredState req1 ChildLocation::School)
  (RequiredState req2 RobotInteraction::Welcome)
  (Constraint Finishes(Head, req1))
)

# Section 3.2, as printed.
(Operator
  (Head SocialContext::Silent)
  (RequiredState req1 OtherChild::Sleeping)
  (Constraint Finishes(Head, req1))
)

# Section 3.2.1: "when OtherChild value is Sleeping then SocialContext will be Silent.
# Otherwise it will be None" (the value is called NoContext, as in FollowMe's requirement).
# Completion: written like Silent, from the reading None.
(Operator
  (Head SocialContext::NoContext)
  (RequiredState req1 OtherChild::None)
  (Constraint Finishes(Head, req1))
)

# --- behaviours ----------------------------------------------------------------------------

# Section 3.2.1, as printed.
# Completion: the duration of saying it (the paper's robot played a short sound); its upper
# bound is the dispatch timeout.
(Operator
  (Head RobotInteraction::FollowMe)
  (RequiredState req1 RobotMoveTo::Bedroom)
  (RequiredState req2 ChildState::SkippingSchool)
  (RequiredState req3 SocialContext::NoContext)
  (Constraint After(Head, req1))
  (Constraint Duration[1500, INF](req1))
  (Constraint Duration[2000, 20000](Head))
)

# Section 3.2.1, as printed.
# Completion: the duration of showing the message.
(Operator
  (Head RobotInteraction::DisplayFollowMe)
  (RequiredState req1 RobotMoveTo::Bedroom)
  (RequiredState req2 ChildState::SkippingSchool)
  (RequiredState req3 SocialContext::Silent)
  (Constraint After(Head, req1))
  (Constraint Duration[1500, INF](req1))
  (Constraint Duration[2000, 20000](Head))
)

# Section 3.2.1: "Welcome - Robot just says 'welcome' once the child is successfully escorted
# to the school".
# Completion: it needs the child in the school (InTheSchool), and lasts a short while.
(Operator
  (Head RobotInteraction::Welcome)
  (RequiredState req1 ChildState::InTheSchool)
  (Constraint Duration[1000, 20000](Head))
)

# Section 3.2.1: "EscortTo. Used to escort child to the location ... School".
# Completion: escorting needs the child ready to go (Engaged); the upper bound of its duration
# is the dispatch timeout.
(Operator
  (Head EscortTo::School)
  (RequiredState req1 ChildState::Engaged)
  (Constraint Duration[3000, 180000](Head))
)

# Section 3.2.1: "RobotMovesTo. School - Robot moves to schoolroom. Bedroom - Robot moves to
# bedroom."
# Completion: a navigation takes some time; the upper bound is the dispatch timeout.
(Operator
  (Head RobotMoveTo::Bedroom)
  (Constraint Duration[1500, 120000](Head))
)

(Operator
  (Head RobotMoveTo::School)
  (Constraint Duration[1500, 120000](Head))
)
