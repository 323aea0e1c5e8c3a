// planner_node: the planner as a ROS service, so that the teaching core never writes temporary
// files. Launched as `planner`, it serves /planner/plan (iropro/Plan): domain and problem PDDL text
// in; outcome, steps, message, warnings and hint material out.
//
// Private parameters (defaults in launch/planner.launch):
//   ~time_limit       CPU seconds per request when the request says 0 (all limits are CPU time)
//   ~memory_limit_mb  resident-memory budget of this process while planning
//   ~optimal_time_limit  seconds for the optimal search of a request that asks for a shortest
//                        plan and says 0 (then the satisficing search answers, with a warning)
//   ~improve_time_limit  seconds to shorten a satisficing plan (stops early once it is proved
//                        shortest; 0 = answer with the first plan)
//   ~search           the satisficing search by name (iropro_ff --search): the library's default
//                     unless set; an unknown name is logged as an error and the default used
#include <ros/ros.h>

#include "iropro/Plan.h"
#include "iropro/planner/planner.h"

namespace {

class PlannerService {
 public:
  explicit PlannerService(ros::NodeHandle& pnh) {
    pnh.param("time_limit", time_limit_, 10.0);
    int mem = 2048;
    pnh.param("memory_limit_mb", mem, 2048);
    memory_limit_mb_ = mem > 0 ? std::size_t(mem) : 0;
    pnh.param("optimal_time_limit", optimal_time_limit_, 3.0);
    pnh.param("improve_time_limit", improve_time_limit_, 1.0);
    const std::string fallback = iropro::planner::searchName(search_);
    std::string search;
    pnh.param("search", search, fallback);
    if (!iropro::planner::setSearchByName(search, search_))
      ROS_ERROR("planner: ~search '%s' is not a search (%s): using %s", search.c_str(), iropro::planner::kSearchNames,
                fallback.c_str());
    server_ = pnh.advertiseService("plan", &PlannerService::plan, this);
    ROS_INFO("planner: serving %s (search %s, time limit %.1f s, optimal search %.1f s, memory limit %zu MB)",
             server_.getService().c_str(), iropro::planner::searchName(search_).c_str(), time_limit_,
             optimal_time_limit_, memory_limit_mb_);
  }

 private:
  bool plan(iropro::Plan::Request& req, iropro::Plan::Response& res) {
    using namespace iropro::planner;
    PlannerOptions opt = search_;
    opt.time_limit_s = req.time_limit > 0 ? req.time_limit : time_limit_;
    opt.memory_limit_mb = memory_limit_mb_;
    opt.optimal = req.optimal;
    opt.improve_time_s = improve_time_limit_;
    opt.optimal_time_limit_s = req.optimal_time_limit > 0 ? req.optimal_time_limit : optimal_time_limit_;
    Planner planner(opt);
    planner.setProgressCallback([](const std::string& line) { ROS_DEBUG("planner: %s", line.c_str()); });
    PlannerResult r = planner.solve(req.domain_pddl, "domain", req.problem_pddl, "problem");
    res.outcome = uint8_t(r.outcome);
    for (const PlanStep& s : r.steps) {
      iropro::PlanStep step;
      step.action = s.action;
      step.args = s.args;
      step.text = s.pddl();
      res.steps.push_back(step);
    }
    res.message = r.message;
    res.warnings = r.warnings;
    res.unreachable_goals = r.unreachable_goals;
    res.impossible_actions = r.impossible_actions;
    res.seconds = r.seconds;
    res.expanded_states = r.search.expanded;
    res.optimal = r.optimal;
    if (r.outcome == PlanOutcome::kParseError) ROS_WARN("planner: %s", r.message.c_str());
    else
      ROS_INFO("planner: %s (%s, %.1f ms, %llu states expanded)", outcomeName(r.outcome), r.message.c_str(),
               r.seconds * 1e3, (unsigned long long)r.search.expanded);
    return true;
  }

  iropro::planner::PlannerOptions search_;  // the search configuration; limits are per request
  double time_limit_ = 10.0;
  double optimal_time_limit_ = 3.0;
  double improve_time_limit_ = 1.0;
  std::size_t memory_limit_mb_ = 2048;
  ros::ServiceServer server_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "planner");
  ros::NodeHandle pnh("~");
  PlannerService service(pnh);
  ros::spin();
  return 0;
}
