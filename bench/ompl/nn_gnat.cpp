// OMPL's GNAT on the points planscope-bench writes: incremental build (one add per point, as
// a planner adds nodes), then kNN and range queries. Prints one line per query kind:
//   <kind> <ns per query> <checksum>
// Usage: nn_gnat SPACE POINTS QUERIES K RCOUNT   (SPACE: se3 | se2 | rn; files: one point a line)
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsGNAT.h>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "rows.h"

namespace ob = ompl::base;
using Clock = std::chrono::steady_clock;


int main(int argc, char** argv) {
  if (argc != 6) { std::fprintf(stderr, "usage: nn_gnat SPACE POINTS QUERIES K RCOUNT\n"); return 2; }
  std::string kind = argv[1];
  auto pts = rows(argv[2]), qs = rows(argv[3]);
  unsigned k = std::stoul(argv[4]);
  unsigned rcount = std::stoul(argv[5]);
  ob::StateSpacePtr space;
  if (kind == "se3") {
    auto s = std::make_shared<ob::SE3StateSpace>();
    ob::RealVectorBounds b(3); b.setLow(-10); b.setHigh(10); s->setBounds(b); space = s;
  } else if (kind == "se2") {
    auto s = std::make_shared<ob::SE2StateSpace>();
    ob::RealVectorBounds b(2); b.setLow(-10); b.setHigh(10); s->setBounds(b); space = s;
  } else {
    auto s = std::make_shared<ob::RealVectorStateSpace>(pts[0].size());
    s->setBounds(-10, 10); space = s;
  }
  space->setup();
  auto make = [&](const std::vector<double>& v) {
    ob::State* st = space->allocState();
    space->copyFromReals(st, v);
    return st;
  };
  std::vector<ob::State*> states, queries;
  for (auto& p : pts) states.push_back(make(p));
  for (auto& q : qs) queries.push_back(make(q));
  ompl::NearestNeighborsGNAT<ob::State*> nn;
  nn.setDistanceFunction([&](ob::State* a, ob::State* b) { return space->distance(a, b); });
  auto t0 = Clock::now();
  for (auto* s : states) nn.add(s);
  auto t1 = Clock::now();
  double sum = 0;
  for (auto* q : queries) sum += space->distance(q, nn.nearest(q));
  auto t2 = Clock::now();
  std::vector<ob::State*> res;
  // The radius of query 0's rcount nearest points, as planscope-bench picks its own.
  nn.nearestK(queries[0], rcount, res);
  double r = space->distance(queries[0], res.back());
  size_t count = 0;
  for (auto* q : queries) { nn.nearestK(q, k, res); count += res.size(); }
  auto t3 = Clock::now();
  size_t inrange = 0;
  for (auto* q : queries) { nn.nearestR(q, r, res); inrange += res.size(); }
  auto t4 = Clock::now();
  auto ns = [](auto a, auto b, size_t n) {
    return std::chrono::duration<double, std::nano>(b - a).count() / n;
  };
  std::printf("add %.0f %zu\n", ns(t0, t1, states.size()), states.size());
  std::printf("nearest %.0f %.6f\n", ns(t1, t2, queries.size()), sum);
  std::printf("k-nearest %.0f %zu\n", ns(t2, t3, queries.size()), count);
  std::printf("range %.0f %zu\n", ns(t3, t4, queries.size()), inrange);
}
