# A robot in a children's playroom: every form of the language in one small domain.
(Domain Playroom)

(Sensor Room (Values Empty Playing Napping))     ; what the room's camera reports
(Sensor Light (Values On Off))
(ContextVariable Mood (Values Busy Resting))
(Actuator Robot (Values Tidy Sing Hum Fetch))
(Behavior Lamp (Values Dim))                     ; Behavior is another spelling of Actuator
(Resource Arms 1)
(TimelinesToShow Room Light Mood Robot Lamp Toys)

# --- context inference: a context value is justified by readings -------------------------
(Operator                                        ; the paper's keyword, read as SimpleOperator
  (Head Mood::Resting)
  (RequiredState req1 Room::Napping)
  (RequiredState req2 Lamp::Dim)                 ; an actuator requirement: a proactive goal
  (Constraint Finishes(Head, req1))
  (Constraint Contains(Head, req2)))

(SimpleOperator
  (Head Mood::Busy)
  (RequiredState req1 Room::Playing)
  (Constraint Finishes(Head, req1)))

# --- behaviours ----------------------------------------------------------------------------
(PlanningOperator                                ; only here is AchievedState an effect
  (Head Robot::Tidy)
  (RequiredState req1 Toys::Scattered)           ; Toys is undeclared: an ordinary variable
  (AchievedState eff1 Toys::Away)
  (RequiredResource Arms(1))
  (Constraint Overlaps(req1, Head))
  (Constraint Meets(req1, eff1))
  (Constraint Duration[5000, 60000](Head)))

(SimpleOperator
  (Head Robot::Fetch)
  (RequiredResource Arms(1))
  (Constraint Duration[2000, 30000](Head))
  (Constraint Release[1000, INF](Head)))         ; a unary relation takes one argument

(SimpleOperator (Head Lamp::Dim) (Constraint Duration[1000, INF](Head)))
(SimpleOperator (Head Robot::Hum) (Constraint Duration[3000, 10000](Head)))
(SimpleOperator (Head Robot::Sing) (Constraint Duration[3000, 10000](Head)))

# --- the norm extension --------------------------------------------------------------------
(Property Robot::Sing (Modality Sound) (Volume Loud))
(Property Robot::Hum (Modality Sound) (Volume Soft))
(Property Robot::Tidy (Volume Loud))
(Cost Robot::Sing 1)

(SocialNorm QuietAtNap                           ; no loud behaviour while the child rests
  (Context Mood::Resting)
  (Forbidden (Volume Loud))
  (Weight 4))                                    ; soft under --norms soft

(SocialNorm Lullaby                              ; hum or sing while he rests in the dark
  (Context Mood::Resting)
  (Scope Light::Off)
  (Obliged (Modality Sound))
  (Constraint During(Obliged, Scope)))

(Controllable Lamp)                              ; read and ignored, with a note
