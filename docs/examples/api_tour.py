"""A tour of smtplan's Python API, cell by cell (run it: ``python docs/examples/api_tour.py``).

An office robot delivers a message to whoever sits at a desk: it can announce it (a sound) or
show a note on its screen (which costs more).  A norm asks for quiet while the phone rings.
We build the domain and the scenario in code, plan, read the plan's bounds and violations,
ask why, change the scenario, and run it in the closed loop with a robot of our own.
"""

# %% The domain, from a string (smtplan.load_domain reads a file the same way)
import smtplan

DOMAIN = """
(Domain Office)
(Sensor Desk (Values Occupied Free))
(Sensor Phone (Values Ringing Silent))
(ContextVariable Visit (Values Due))
(ContextVariable Call (Values OnCall))
(Actuator Robot (Values Announce ShowNote))
(Property Robot::Announce (Modality Sound))
(Property Robot::ShowNote (Modality Screen))
(Cost Robot::ShowNote 3)
(SocialNorm QuietDuringCalls
  (Context Call::OnCall)
  (Forbidden (Modality Sound))
  (Weight 10))
(Operator (Head Visit::Due) (RequiredState req1 Desk::Occupied)
  (RequiredState req2 Robot::Announce) (Constraint Finishes(Head, req1)))
(Operator (Head Visit::Due) (RequiredState req1 Desk::Occupied)
  (RequiredState req2 Robot::ShowNote) (Constraint Finishes(Head, req1)))
(Operator (Head Call::OnCall) (RequiredState req1 Phone::Ringing)
  (Constraint Finishes(Head, req1)))
(SimpleOperator (Head Robot::Announce) (Constraint Duration[2000, 10000](Head)))
(SimpleOperator (Head Robot::ShowNote) (Constraint Duration[2000, 10000](Head)))
"""
domain = smtplan.parse_domain(DOMAIN, "office.ddl")
print("norms:", [n.name for n in domain.norms])

# %% A scenario in code: someone at the desk, the phone ringing (no end in sight), soft norms
sc = smtplan.build_scenario(
    domain,
    horizon=60_000,
    end=30_000,
    readings={"Desk": [(0, "Occupied")], "Phone": [(0, "Ringing")]},
    norms="soft",
    name="office",
)

# %% Plan one moment and read the plan: activities with flexible bounds, violations, costs
plan = smtplan.plan(sc, at=1000)
print("status:", plan.status.value, "optimal:", plan.optimal)
for a in plan.new_activities():
    print(f"  {a.ref}  start {a.start}  end {a.end}  ({a.origin.value})")
print("violations:", [(v.norm, v.weight) for v in plan.violations])
print("cost:", plan.cost_violations, "+", plan.cost_behaviours)

# %% Why a note and not an announcement?  Plan again without the norm and compare
why = smtplan.drop_norm(sc, "QuietDuringCalls", at=1000)
print(why.to_text())

# %% A changed copy, checked like a file: the norm now weighs less than the note costs
cheap = smtplan.replace(sc, weights={"QuietDuringCalls": 1})
cheap_plan = smtplan.plan(cheap, at=1000)
behaviours = [str(a.ref) for a in cheap_plan.new_activities() if a.role is smtplan.Role.ACTUATOR]
print("with weight 1:", behaviours)
print("violations:", [(v.norm, v.weight) for v in cheap_plan.violations])


# %% A robot of our own: it implements the Executor protocol and finishes each behaviour late
class SlowRobot:
    """Carries out each behaviour in twice its minimum duration, and remembers what it did."""

    def __init__(self) -> None:
        self.running: dict[int, smtplan.DispatchMessage] = {}
        self.log: list[str] = []

    def target(self, behaviour: smtplan.ActivityRef) -> tuple[float, float] | None:
        return None  # no navigation in this domain

    def dispatch(self, message: smtplan.DispatchMessage) -> None:
        self.running[message.activity_id] = message
        self.log.append(f"{message.time} ms: start {message.behaviour}")

    def cancel(self, activity_id: int, now: int) -> None:
        self.running.pop(activity_id, None)

    def poll(self, now: int) -> list[smtplan.Feedback]:
        out = []
        for aid, m in list(self.running.items()):
            if now >= m.time + 2 * max(m.min_duration_ms, 1):
                out.append(smtplan.Feedback(aid, smtplan.FeedbackStatus.SUCCEEDED, now))
                del self.running[aid]
        return out


robot = SlowRobot()
result = smtplan.run(sc, executor=robot)
print("\n".join(robot.log))
print("dispatched:", result.summary["dispatched"], "violations:", result.summary["violations"])
print("events:", len(result.events), "first:", result.events[0]["type"])
