# The outcome of solving a problem, or the hints for it (iropro_core's ~solve, ~show_hints,
# latched on ~current_plan).
string OUTCOME_PLAN_FOUND=plan found
string OUTCOME_GOAL_TRUE=goal already true
string OUTCOME_NO_PLAN=no plan
string OUTCOME_PLANNER_ERROR=planner error
string OUTCOME_TIMEOUT=timeout

string problem
string outcome            # one of the OUTCOME_ strings; empty for hints without a solve
string message
PlanStep[] steps          # each with its plain-English text
string[] hints            # why there is no plan, each pointing at the fix
string[] hint_kinds       # parallel to hints: goal_true, contradictory_goal, unknown_object,
                          # unusable_object, unreachable_goal, impossible_precondition, planner,
                          # no_actions
string[] warnings
float64 seconds
uint64 expanded_states
bool optimal_requested    # a shortest plan was asked for (a problem of the thesis's size)
bool optimal              # ... and the planner proved this plan shortest
bool reach_checked        # the planner was given the arms' reach (iropro.core.reach)
bool at_edge              # no plan kept every step well inside the arms' reach: some step
                          # works at the edge of it (the warnings say which)
float64 reach_seconds     # the time to work the reach out for this problem
string planner_domain_pddl    # what the planner was given: reach-aware, objects renamed
string planner_problem_pddl
