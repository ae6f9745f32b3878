// OMPL's C++ planners recorded through planscope's C ABI: a planscope problem (an OMPL.app
// .cfg, or planscope's TOML) planned on by OMPL's RRTConnect, RRT, PRM or KPIECE1 with states
// checked by planscope, written to a planscope log.
//
// Usage: record_ompl PROBLEM PLANNER SEED SECONDS OUT.mcap [GRAPH.json]
//        record_ompl PROBLEM PLANNER SEED SECONDS --plain
// With GRAPH.json, OMPL's PlannerData is also written there (for a check of the log against
// it). --plain runs the same planner with OMPL's default motion validator and no recording.
// Prints one JSON line: what OMPL's graph has and what the log mapped.
#include <ompl/base/PlannerData.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>

#include "planscope_ompl.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

static void list(std::ostream& o, const planscope::Config& q) {
  o << '[';
  for (size_t i = 0; i < q.size(); ++i) {
    if (i) o << ',';
    o << q[i];
  }
  o << ']';
}

int main(int argc, char** argv) {
  if (argc < 6) {
    std::fprintf(stderr, "usage: record_ompl PROBLEM PLANNER SEED SECONDS OUT.mcap [GRAPH.json] | --plain\n");
    return 2;
  }
  std::string name = argv[2], out = argv[5];
  bool plain = out == "--plain";
  ompl::RNG::setSeed(std::stoul(argv[3]));
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  PlanscopeProblem* problem = planscope_problem_open(argv[1]);
  if (problem == nullptr) {
    std::fprintf(stderr, "error: %s\n", planscope_last_error());
    return 2;
  }
  size_t axes = planscope_problem_translation_axes(problem), dof = planscope_problem_coords(problem);
  bool planar = axes == 2;
  if (dof != (planar ? 3u : 7u)) {
    std::fprintf(stderr, "error: %s: a rigid body in SE(2) or SE(3) is needed\n", argv[1]);
    return 2;
  }
  std::vector<double> lo(axes), hi(axes);
  planscope_problem_bounds(problem, lo.data(), hi.data(), axes);
  ob::RealVectorBounds b(axes);
  for (size_t i = 0; i < axes; ++i) { b.setLow(i, lo[i]); b.setHigh(i, hi[i]); }
  ob::StateSpacePtr space;
  if (planar) { auto s = std::make_shared<ob::SE2StateSpace>(); s->setBounds(b); space = s; }
  else { auto s = std::make_shared<ob::SE3StateSpace>(); s->setBounds(b); space = s; }
  auto si = std::make_shared<ob::SpaceInformation>(space);
  auto calls = std::make_shared<planscope::Calls>(planar);
  if (plain) {
    si->setStateValidityChecker([&](const ob::State* s) {
      planscope::Config q = planscope::config(s, planar);
      return si->satisfiesBounds(s) && planscope_problem_is_valid(problem, q.data(), q.size()) == 1;
    });
  } else {
    si->setStateValidityChecker(std::make_shared<planscope::RecordingValidityChecker>(si, problem, calls));
    si->setMotionValidator(std::make_shared<planscope::RecordingMotionValidator>(si, calls));
  }
  si->setup();
  auto state = [&](int goal) {
    planscope::Config q(dof);
    planscope_problem_end(problem, goal, q.data(), dof);
    ob::ScopedState<> s(space);
    if (planar) {
      auto* p = s->as<ob::SE2StateSpace::StateType>();
      p->setXY(q[0], q[1]);
      p->setYaw(q[2]);
    } else {
      auto* p = s->as<ob::SE3StateSpace::StateType>();
      p->setXYZ(q[0], q[1], q[2]);
      p->rotation().x = q[3]; p->rotation().y = q[4]; p->rotation().z = q[5]; p->rotation().w = q[6];
    }
    return s;
  };
  og::SimpleSetup ss(si);
  ss.setStartAndGoalStates(state(0), state(1));
  ob::PlannerPtr pl;
  double step = std::numeric_limits<double>::quiet_NaN();
  if (name == "rrtconnect") pl = std::make_shared<og::RRTConnect>(si);
  else if (name == "rrt") pl = std::make_shared<og::RRT>(si);
  else if (name == "kpiece1") pl = std::make_shared<og::KPIECE1>(si);
  else if (name == "prm") pl = std::make_shared<og::PRM>(si);
  else {
    std::fprintf(stderr, "error: planner %s: this example has rrtconnect, rrt, kpiece1, prm\n", name.c_str());
    return 2;
  }
  ss.setPlanner(pl);
  ss.setup();
  if (auto* r = dynamic_cast<og::RRTConnect*>(pl.get())) step = r->getRange();
  if (auto* r = dynamic_cast<og::RRT*>(pl.get())) step = r->getRange();
  if (auto* r = dynamic_cast<og::KPIECE1*>(pl.get())) step = r->getRange();
  calls->start();
  bool solved = ss.solve(std::stod(argv[4])) == ob::PlannerStatus::EXACT_SOLUTION;
  double seconds = ss.getLastPlanComputationTime();
  ob::PlannerData pd(si);
  pl->getPlannerData(pd);
  std::cout << "{\"vertices\": " << pd.numVertices() << ", \"edges\": " << pd.numEdges()
            << ", \"solved\": " << (solved ? "true" : "false") << ", \"seconds\": " << seconds;
  if (!plain) {
    std::vector<planscope::Call> got = calls->take();
    std::vector<planscope::Config> path;
    if (solved)
      for (auto* s : ss.getSolutionPath().getStates()) path.push_back(planscope::config(s, planar));
    planscope::Written w;
    try {
      w = planscope::write(out, problem, "ompl-cpp-" + name, std::stoul(argv[3]), pd, got, name != "prm", step,
                           seconds, solved, path);
    } catch (const planscope::OpenError& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 1;
    }
    std::cout << ", \"nodes\": " << w.nodes << ", \"motions\": " << w.motions << ", \"unmapped_motions\": "
              << w.unmapped << ", \"late_vertices\": " << w.late << ", \"moved_parents\": " << w.moved_parents
              << ", \"solution_logged\": " << (w.solution_logged ? "true" : "false");
    if (argc > 6) {
      std::ofstream g(argv[6]);
      g.precision(17);
      g << "{\"vertices\": [";
      for (unsigned i = 0; i < pd.numVertices(); ++i) {
        if (i) g << ',';
        list(g, planscope::config(pd.getVertex(i).getState(), planar));
      }
      g << "], \"tags\": [";
      for (unsigned i = 0; i < pd.numVertices(); ++i) g << (i ? "," : "") << pd.getVertex(i).getTag();
      g << "], \"edges\": [";
      bool first = true;
      for (unsigned i = 0; i < pd.numVertices(); ++i) {
        std::vector<unsigned int> e;
        pd.getEdges(i, e);
        for (unsigned j : e) { g << (first ? "" : ",") << '[' << i << ',' << j << ']'; first = false; }
      }
      g << "], \"starts\": [";
      for (unsigned i = 0; i < pd.numStartVertices(); ++i) g << (i ? "," : "") << pd.getStartIndex(i);
      g << "], \"goals\": [";
      for (unsigned i = 0; i < pd.numGoalVertices(); ++i) g << (i ? "," : "") << pd.getGoalIndex(i);
      g << "], \"motion_checks\": " << w.motions << ", \"seconds\": " << seconds
        << ", \"solved\": " << (solved ? "true" : "false") << "}\n";
    }
  }
  std::cout << "}" << std::endl;
  planscope_problem_free(problem);
  return 0;
}
