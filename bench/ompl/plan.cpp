// OMPL 1.5's planners on the problem planscope-bench writes (the same triangles in planscope's
// frame, bounds, start and goal), with FCL validity checking as OMPL.app does it (one
// fcl::collide of BVHModel<OBBRSS>s per state) and OMPL's defaults (longest valid segment 1 %
// of the space's extent, RRTConnect's range 0.2 of it).
// Usage: plan DIR PLANNER SEED [NODES K [LIMIT]]   (PLANNER: rrtconnect, until solved or LIMIT
// seconds (default: none) | prm, NODES
// milestones with K neighbours). Prints: <wall s> <solved 0|1> <states> <checks>
#include <fcl/fcl.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/base/PlannerData.h>
#include <ompl/util/RandomNumbers.h>
#include <ompl/util/Console.h>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mesh.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;


int main(int argc, char** argv) {
  if (argc < 4) { std::fprintf(stderr, "usage: plan DIR PLANNER SEED [NODES K]\n"); return 2; }
  std::string dir = argv[1], planner = argv[2];
  ompl::RNG::setSeed(std::stoul(argv[3]));
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  auto bounds = rows(dir + "/bounds.txt");  // one "lo hi" per translation axis
  auto ends = rows(dir + "/ends.txt");      // start, goal: x y [z] then theta or qx qy qz qw
  bool planar = bounds.size() == 2;
  ob::StateSpacePtr space;
  ob::RealVectorBounds b(bounds.size());
  for (size_t i = 0; i < bounds.size(); ++i) { b.setLow(i, bounds[i][0]); b.setHigh(i, bounds[i][1]); }
  if (planar) { auto s = std::make_shared<ob::SE2StateSpace>(); s->setBounds(b); space = s; }
  else { auto s = std::make_shared<ob::SE3StateSpace>(); s->setBounds(b); space = s; }
  og::SimpleSetup ss(space);
  auto world = std::make_shared<fcl::CollisionObjectd>(model(dir + "/world.txt"), fcl::Transform3d::Identity());
  auto robotModel = model(dir + "/robot.txt");
  std::atomic<unsigned long> checks{0};
  ss.setStateValidityChecker([&](const ob::State* st) {
    ++checks;
    if (!space->satisfiesBounds(st)) return false;
    fcl::Transform3d t = fcl::Transform3d::Identity();
    if (planar) {
      auto* s = st->as<ob::SE2StateSpace::StateType>();
      t.linear() = Eigen::AngleAxisd(s->getYaw(), fcl::Vector3d::UnitZ()).toRotationMatrix();
      t.translation() = fcl::Vector3d(s->getX(), s->getY(), 0.0);
    } else {
      auto* s = st->as<ob::SE3StateSpace::StateType>();
      auto& r = s->rotation();
      t.linear() = fcl::Quaterniond(r.w, r.x, r.y, r.z).toRotationMatrix();
      t.translation() = fcl::Vector3d(s->getX(), s->getY(), s->getZ());
    }
    fcl::CollisionObjectd robot(robotModel, t);
    fcl::CollisionRequestd req;
    fcl::CollisionResultd res;
    return fcl::collide(&robot, world.get(), req, res) == 0;
  });
  ss.getSpaceInformation()->setStateValidityCheckingResolution(0.01);
  auto state = [&](const std::vector<double>& v) {
    ob::ScopedState<> s(space);
    if (planar) {
      auto* p = s->as<ob::SE2StateSpace::StateType>();
      p->setXY(v[0], v[1]); p->setYaw(v[2]);
    } else {
      auto* p = s->as<ob::SE3StateSpace::StateType>();
      p->setXYZ(v[0], v[1], v[2]);
      p->rotation().x = v[3]; p->rotation().y = v[4]; p->rotation().z = v[5]; p->rotation().w = v[6];
    }
    return s;
  };
  ss.setStartAndGoalStates(state(ends[0]), state(ends[1]));
  auto t0 = std::chrono::steady_clock::now();
  bool solved = false;
  unsigned long states = 0;
  if (planner == "rrtconnect") {
    ss.setPlanner(std::make_shared<og::RRTConnect>(ss.getSpaceInformation()));
    ss.setup();
    double limit = argc > 6 ? std::stod(argv[6]) : 0.0;
    auto ptc = limit > 0 ? ob::timedPlannerTerminationCondition(limit)
                         : ob::plannerNonTerminatingCondition();
    solved = ss.solve(ptc) == ob::PlannerStatus::EXACT_SOLUTION;
  } else {
    unsigned long nodes = argc > 4 ? std::stoul(argv[4]) : 3000;
    unsigned k = argc > 5 ? std::stoul(argv[5]) : 20;
    auto prm = std::make_shared<og::PRM>(ss.getSpaceInformation());
    prm->setMaxNearestNeighbors(k);
    ss.setPlanner(prm);
    ss.setup();
    prm->growRoadmap(ob::PlannerTerminationCondition([&] { return prm->milestoneCount() >= nodes; }));
    solved = false;
  }
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ob::PlannerData pd(ss.getSpaceInformation());
  ss.getPlannerData(pd);
  states = pd.numVertices();
  std::printf("%.4f %d %lu %lu %u\n", s, solved ? 1 : 0, states, checks.load(), pd.numEdges());
}
