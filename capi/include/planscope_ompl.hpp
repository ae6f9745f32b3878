// OMPL's C++ planners recorded to planscope logs, through planscope's C ABI (planscope.h).
//
// Install a RecordingValidityChecker and a RecordingMotionValidator on the SpaceInformation
// (they check states on a planscope problem and note every call, with the time solve() made it;
// the motion validator is OMPL's DiscreteMotionValidator, so partial motions are OMPL's own),
// call Calls::start() just before solve(), and after it write(...) replays the calls onto the
// planner's PlannerData: the log's nodes, edges, trees and parents are OMPL's (the rules of
// python/planscope_ompl/graph.py, the Python bridge's), each event at its call's time, the run's
// time OMPL's. States (SE(2), SE(3)) are in planscope's layout: x y theta, x y z qx qy qz qw.
#pragma once

#include <ompl/base/DiscreteMotionValidator.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "planscope.h"

namespace planscope {

namespace ob = ompl::base;
using Config = std::vector<double>;

/// A state in planscope's layout.
inline Config config(const ob::State* s, bool planar) {
  if (planar) {
    auto* p = s->as<ob::SE2StateSpace::StateType>();
    return {p->getX(), p->getY(), p->getYaw()};
  }
  auto* p = s->as<ob::SE3StateSpace::StateType>();
  const auto& r = p->rotation();
  return {p->getX(), p->getY(), p->getZ(), r.x, r.y, r.z, r.w};
}

/// One checker call: a state check, or a motion check (with OMPL's last valid state when the
/// planner asked for it and the motion failed part-way).
struct Call {
  bool motion = false;
  Config a, b, last_valid;
  bool ok = false;
  bool partial = false;
  uint64_t checks = 0;
  uint64_t t_ns = 0;
};

/// The calls of one solve(), in the order OMPL made them (PRM checks on two threads).
class Calls {
 public:
  explicit Calls(bool planar) : planar_(planar) { start(); }
  /// Drops the calls so far and restarts the clock: call it just before solve().
  void start() {
    std::lock_guard<std::mutex> g(m_);
    calls_.clear();
    t0_ = std::chrono::steady_clock::now();
  }
  uint64_t now() const {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0_).count();
  }
  void add(Call c) {
    std::lock_guard<std::mutex> g(m_);
    c.t_ns = now();
    calls_.push_back(std::move(c));
  }
  std::vector<Call> take() {
    std::lock_guard<std::mutex> g(m_);
    return calls_;
  }
  bool planar() const { return planar_; }

 private:
  bool planar_;
  std::mutex m_;
  std::vector<Call> calls_;
  std::chrono::steady_clock::time_point t0_;
};

/// The state checks of the motion this thread is checking (-1: none).
inline long& motionChecks() {
  static thread_local long n = -1;
  return n;
}

/// States checked on a planscope problem (bounds, then collision), each call noted; a state
/// checked inside a motion check counts toward that motion instead.
class RecordingValidityChecker : public ob::StateValidityChecker {
 public:
  RecordingValidityChecker(const ob::SpaceInformationPtr& si, const PlanscopeProblem* p, std::shared_ptr<Calls> calls)
      : ob::StateValidityChecker(si), p_(p), calls_(std::move(calls)) {}
  bool isValid(const ob::State* s) const override {
    Config q = config(s, calls_->planar());
    bool ok = si_->satisfiesBounds(s) && planscope_problem_is_valid(p_, q.data(), q.size()) == 1;
    if (motionChecks() >= 0) {
      ++motionChecks();
    } else {
      Call c;
      c.a = std::move(q);
      c.ok = ok;
      calls_->add(std::move(c));
    }
    return ok;
  }

 private:
  const PlanscopeProblem* p_;
  std::shared_ptr<Calls> calls_;
};

/// OMPL's DiscreteMotionValidator, each motion check noted with its state checks and, for the
/// form that asks for it, the last valid state: the planner is the one OMPL's defaults give.
class RecordingMotionValidator : public ob::DiscreteMotionValidator {
 public:
  RecordingMotionValidator(const ob::SpaceInformationPtr& si, std::shared_ptr<Calls> calls)
      : ob::DiscreteMotionValidator(si), calls_(std::move(calls)) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    Call c = begin(s1, s2);
    bool ok = ob::DiscreteMotionValidator::checkMotion(s1, s2);
    note(std::move(c), ok, nullptr);
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& lastValid) const override {
    // Before the check: the last valid state may be written into s2 itself (PRM's bounce
    // walks pass the target as lastValid.first).
    Call c = begin(s1, s2);
    bool ok = ob::DiscreteMotionValidator::checkMotion(s1, s2, lastValid);
    note(std::move(c), ok, ok ? nullptr : &lastValid);
    return ok;
  }

 private:
  Call begin(const ob::State* s1, const ob::State* s2) const {
    Call c;
    c.motion = true;
    c.a = config(s1, calls_->planar());
    c.b = config(s2, calls_->planar());
    motionChecks() = 0;
    return c;
  }
  void note(Call c, bool ok, const std::pair<ob::State*, double>* lv) const {
    c.ok = ok;
    c.checks = static_cast<uint64_t>(motionChecks());
    motionChecks() = -1;
    if (lv != nullptr && lv->first != nullptr && lv->second > 0.0) {
      c.partial = true;
      c.last_valid = config(lv->first, calls_->planar());
    }
    calls_->add(std::move(c));
  }
  std::shared_ptr<Calls> calls_;
};

/// OMPL's PlannerData in planscope's terms: one vertex per configuration, undirected edges,
/// trees rooted at the start (then goal) vertices, each vertex's parents towards its root.
struct Graph {
  std::vector<Config> config;          // by canonical vertex
  std::map<Config, size_t> vertex;     // configuration -> canonical vertex
  std::set<std::pair<size_t, size_t>> edges;
  std::vector<size_t> starts, goals;
  std::vector<std::set<size_t>> parents;
  std::vector<long> tree;
  bool trees = false;

  static std::pair<size_t, size_t> key(size_t a, size_t b) { return {std::min(a, b), std::max(a, b)}; }

  Graph(const ob::PlannerData& pd, bool planar, bool treeGraph, const Config& start, const Config& goal) : trees(treeGraph) {
    size_t n = pd.numVertices();
    std::vector<size_t> canon(n);
    std::vector<int> tags(n);
    for (size_t i = 0; i < n; ++i) {
      Config q = planscope::config(pd.getVertex(i).getState(), planar);
      auto it = vertex.find(q);
      if (it == vertex.end()) {
        it = vertex.emplace(q, config.size()).first;
        config.push_back(q);
      }
      canon[i] = it->second;
      tags[i] = pd.getVertex(i).getTag();
    }
    std::vector<std::pair<size_t, size_t>> directed;
    for (size_t i = 0; i < n; ++i) {
      std::vector<unsigned int> out;
      pd.getEdges(i, out);
      for (unsigned int j : out) {
        directed.emplace_back(i, j);
        if (canon[i] != canon[j]) edges.insert(key(canon[i], canon[j]));
      }
    }
    for (unsigned i = 0; i < pd.numStartVertices(); ++i) starts.push_back(canon[pd.getStartIndex(i)]);
    for (unsigned i = 0; i < pd.numGoalVertices(); ++i) goals.push_back(canon[pd.getGoalIndex(i)]);
    if (starts.empty() && vertex.count(start)) starts.push_back(vertex[start]);
    if (goals.empty() && vertex.count(goal)) goals.push_back(vertex[goal]);
    parents.assign(config.size(), {});
    tree.assign(config.size(), -1);
    if (!treeGraph) return;
    // OMPL's bidirectional planners tag their trees 1 and 2; the edge between the trees (or
    // between copies of one state) is not a tree edge.
    std::set<int> nonzero;
    for (int t : tags) if (t) nonzero.insert(t);
    bool byTag = nonzero.size() <= 2;
    std::vector<std::vector<size_t>> adj(n);
    for (auto [i, j] : directed) {
      bool joins = (byTag && tags[i] != tags[j] && tags[i] && tags[j]) || canon[i] == canon[j];
      if (!joins) { adj[i].push_back(j); adj[j].push_back(i); }
    }
    std::vector<size_t> roots;
    for (size_t i = 0; i < n; ++i) if (std::count(starts.begin(), starts.end(), canon[i])) roots.push_back(i);
    for (size_t i = 0; i < n; ++i) if (std::count(goals.begin(), goals.end(), canon[i])) roots.push_back(i);
    for (size_t i = 0; i < n; ++i) roots.push_back(i);
    std::vector<long> parent(n, -1), treeOf(n, -1);
    std::vector<bool> seen(n, false);
    long trees_ = 0;
    for (size_t r : roots) {
      if (seen[r]) continue;
      seen[r] = true;
      std::vector<size_t> queue{r};
      for (size_t k = 0; k < queue.size(); ++k) {
        size_t v = queue[k];
        treeOf[v] = trees_;
        for (size_t w : adj[v]) if (!seen[w]) { seen[w] = true; parent[w] = static_cast<long>(v); queue.push_back(w); }
      }
      ++trees_;
    }
    for (size_t i = 0; i < n; ++i) {
      size_t c = canon[i];
      if (tree[c] < 0) tree[c] = treeOf[i];
      if (parent[i] >= 0 && canon[parent[i]] != c) parents[c].insert(canon[parent[i]]);
    }
  }
  long find(const Config& q) const {
    auto it = vertex.find(q);
    return it == vertex.end() ? -1 : static_cast<long>(it->second);
  }
};

/// What write() mapped.
struct Written {
  uint64_t nodes = 0, motions = 0, unmapped = 0, late = 0, moved_parents = 0;
  bool solution_logged = false;
};

/// planscope_log_open refused the log's path (bad output, not a failure while writing).
struct OpenError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline void check(int64_t r) {
  if (r < 0) throw std::runtime_error(planscope_last_error());
}

/// The log of one solve(): `calls` replayed onto the planner's `pd`. `tree` for tree planners;
/// `step` is their range (NaN for none); `solveSeconds` OMPL's solve time; `path` OMPL's
/// solution (empty if none). Throws std::runtime_error with planscope's message on failure,
/// after finishing the log.
inline Written write(const std::string& out, const PlanscopeProblem* problem, const std::string& planner, uint64_t seed,
                     const ob::PlannerData& pd, const std::vector<Call>& calls, bool tree, double step,
                     double solveSeconds, bool solved, const std::vector<Config>& path) {
  size_t dof = planscope_problem_coords(problem);
  Config start(dof), goal(dof);
  planscope_problem_end(problem, 0, start.data(), dof);
  planscope_problem_end(problem, 1, goal.data(), dof);
  bool planar = planscope_problem_translation_axes(problem) == 2;
  Graph g(pd, planar, tree, start, goal);
  PlanscopeLog* log = planscope_log_open(out.c_str(), problem, planner.c_str(), seed, step);
  if (log == nullptr) throw OpenError(planscope_last_error());
  Written w;
  std::map<size_t, int64_t> node;      // canonical vertex -> node id
  std::map<int64_t, long> treeOf;       // node id -> tree
  std::set<std::pair<size_t, size_t>> added;
  std::map<int64_t, std::vector<int64_t>> adjacency;
  std::vector<int64_t> uf;
  std::vector<Config> cfgs;
  auto findRoot = [&](int64_t a) { while (uf[a] != a) a = uf[a] = uf[uf[a]]; return a; };
  uint64_t last = 0;
  std::string error;
  auto dist = [&](const Config& a, const Config& b) { return planscope_problem_distance(problem, a.data(), b.data(), a.size()); };
  auto join = [&](size_t a, size_t b) {
    added.insert(Graph::key(a, b));
    int64_t na = node[a], nb = node[b];
    adjacency[na].push_back(nb);
    adjacency[nb].push_back(na);
    uf[findRoot(std::max(na, nb))] = findRoot(std::min(na, nb));
  };
  auto add = [&](size_t v, uint64_t at, int64_t sample, long parent) {
    long t = -1;
    if (tree) t = parent < 0 ? g.tree[v] : treeOf[node[parent]];
    int64_t n = planscope_log_node(log, g.config[v].data(), dof, sample, t, parent < 0 ? -1 : node[parent], at);
    check(n);
    node[v] = n;
    treeOf[n] = t;
    uf.push_back(n);
    cfgs.push_back(g.config[v]);
    if (parent >= 0) join(static_cast<size_t>(parent), v);
    return n;
  };
  auto creatable = [&](long c, long o) -> long {
    if (c < 0 || o < 0 || node.count(c) || !node.count(o)) return -1;
    const auto& ps = g.parents[c];
    if (ps.count(o)) return o;
    bool anyLogged = false;
    for (size_t p : ps) anyLogged = anyLogged || node.count(p);
    if (!ps.empty() && !anyLogged) { ++w.moved_parents; return o; }
    return -1;
  };
  auto pathNow = [&]() {
    std::vector<int64_t> out;
    std::map<int64_t, int64_t> back;
    std::vector<int64_t> queue;
    std::set<int64_t> goals;
    for (size_t v : g.goals) if (node.count(v)) goals.insert(node[v]);
    for (size_t v : g.starts) if (node.count(v)) { back[node[v]] = -1; queue.push_back(node[v]); }
    for (size_t k = 0; k < queue.size(); ++k) {
      int64_t v = queue[k];
      if (goals.count(v)) { for (; v >= 0; v = back[v]) out.push_back(v); std::reverse(out.begin(), out.end()); return out; }
      for (int64_t x : adjacency[v]) if (!back.count(x)) { back[x] = v; queue.push_back(x); }
    }
    return out;
  };
  auto query = [&](const std::vector<int64_t>& ids, uint64_t at) {
    if (ids.empty()) return false;
    double length = 0;
    for (size_t i = 0; i + 1 < ids.size(); ++i) length += dist(cfgs[ids[i]], cfgs[ids[i + 1]]);
    std::vector<uint64_t> u(ids.begin(), ids.end());
    check(planscope_log_query(log, u.data(), u.size(), length, at));
    return true;
  };
  auto connected = [&]() {
    for (size_t s : g.starts) for (size_t t : g.goals)
      if (node.count(s) && node.count(t) && findRoot(node[s]) == findRoot(node[t])) return true;
    return false;
  };
  try {
    for (size_t v : g.starts) if (tree && !node.count(v)) add(v, 0, -1, -1);
    bool reported = false;
    for (const Call& c : calls) {
      uint64_t at = last = std::max(last, c.t_ns);
      planscope_log_iteration(log);
      if (!c.motion) {
        int64_t s = planscope_log_sample(log, c.a.data(), dof, c.ok, 1, tree ? "state" : "node", at);
        check(s);
        long v = g.find(c.a);
        if (c.ok && v >= 0 && !node.count(v) && (!tree || g.parents[v].empty())) add(v, at, tree ? -1 : s, -1);
        continue;
      }
      ++w.motions;
      long v1 = g.find(c.a), v2 = g.find(c.b), vl = c.partial ? g.find(c.last_valid) : -1;
      long site = -1, created = -1;
      bool advanced = false;
      if (tree) {
        std::vector<std::pair<long, long>> pairs;
        if (c.ok) pairs = {{v2, v1}, {v1, v2}};
        if (c.partial) pairs.push_back({vl, v1});
        for (auto [cv, o] : pairs) {
          long p = creatable(cv, o);
          if (p >= 0) { created = add(cv, at, -1, p); site = p; advanced = cv == vl && !c.ok; break; }
        }
      }
      if (site < 0) {
        if (!tree && (c.ok || c.partial)) {
          for (long v : {v1, v2, vl}) if (v >= 0 && !node.count(v) && (c.ok || v != v2)) add(v, at, -1, -1);
        }
        site = node.count(v1) ? v1 : node.count(v2) ? v2 : -1;
      }
      if (site < 0) {
        ++w.unmapped;
        check(planscope_log_sample(log, c.a.data(), dof, 1, 0, "motion-start", at));
        continue;
      }
      // A roadmap's partial motion (PRM's bounce walks) ends at its last valid state.
      if (!tree && !c.ok && vl >= 0 && site == v1 && node.count(vl)) advanced = true;
      long other = advanced ? vl : (site == v1 ? v2 : v1);
      const Config& target = site == v1 ? c.b : c.a;
      int64_t b = other >= 0 && node.count(other) ? node[other] : -1;
      bool isAdded = created >= 0;
      bool graphEdge = b >= 0 && (!tree || treeOf[node[site]] != treeOf[b]);
      bool success = c.ok || advanced;
      if (!isAdded && success && graphEdge && g.edges.count(Graph::key(site, other)) && !added.count(Graph::key(site, other))) {
        join(site, other);
        isAdded = true;
      }
      const Config& end = advanced ? c.last_valid : target;
      check(planscope_log_edge(log, node[site], b, b >= 0 ? nullptr : target.data(), dof, success, isAdded, c.checks,
                               dist(g.config[site], end), tree ? "extend" : "connect", at));
      if (tree) {
        int outcome = c.ok ? 0 : advanced ? 1 : 2;
        check(planscope_log_growth(log, node[site], target.data(), dof, outcome, dist(g.config[site], end),
                                   treeOf[node[site]], created, at));
      }
      if (!reported && connected()) reported = query(pathNow(), at);
    }
    uint64_t total = static_cast<uint64_t>(solveSeconds * 1e9);
    uint64_t endT = std::max(last, total);
    // Vertices no call reached (lazy planners' unchecked ones), parents first.
    std::vector<size_t> left;
    for (size_t v = 0; v < g.config.size(); ++v) if (!node.count(v)) left.push_back(v);
    w.late = left.size();
    while (!left.empty()) {
      std::vector<size_t> keep;
      for (size_t v : left) {
        long p = -1;
        bool waits = false;
        for (size_t q : g.parents[v]) {
          if (node.count(q)) p = static_cast<long>(q);
          else if (std::count(left.begin(), left.end(), q)) waits = true;
        }
        if (p >= 0 || !waits) add(v, endT, -1, p);
        else keep.push_back(v);
      }
      if (keep.size() == left.size()) { for (size_t v : keep) add(v, endT, -1, -1); break; }
      left = keep;
    }
    if (!path.empty()) {
      std::vector<int64_t> ids;
      bool ok = true;
      for (size_t i = 0; i < path.size() && ok; ++i) {
        long v = g.find(path[i]);
        ok = v >= 0 && node.count(v);
        if (!ok) break;
        if (i > 0) {
          long u = g.find(path[i - 1]);
          ok = u == v || added.count(Graph::key(u, v));
        }
        if (ok && (ids.empty() || ids.back() != node[v])) ids.push_back(node[v]);
      }
      if (ok) w.solution_logged = query(ids, endT);
    }
    w.nodes = node.size();
    check(planscope_log_close(log, solved ? "solved" : "time", endT));
  } catch (const std::exception& e) {
    error = e.what();
    planscope_log_close(log, "interrupted", last);
    throw std::runtime_error(error);
  }
  return w;
}

}  // namespace planscope
