// FCL's collision checks on the meshes and robot poses planscope-bench writes (the same
// triangles, in planscope's frame, and the same poses): OMPL.app's FCLStateValidityChecker
// does one fcl::collide of the robot's BVHModel<OBBRSS> against the environment's per state.
// Prints: <checks per second> <collisions>
// Usage: fcl_checks ROBOT_TRIS WORLD_TRIS POSES ROUNDS
//   *_TRIS: "x y z" per vertex, 3 lines per triangle; POSES: "x y z qx qy qz qw" per line.
#include <fcl/fcl.h>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "mesh.h"



int main(int argc, char** argv) {
  if (argc != 5) { std::fprintf(stderr, "usage: fcl_checks ROBOT_TRIS WORLD_TRIS POSES ROUNDS\n"); return 2; }
  auto robot = model(argv[1]);
  auto world = model(argv[2]);
  auto poses = rows(argv[3]);
  int rounds = std::stoi(argv[4]);
  fcl::CollisionObjectd env(world, fcl::Transform3d::Identity());
  fcl::CollisionObjectd rob(robot, fcl::Transform3d::Identity());
  std::vector<fcl::Transform3d> tf;
  for (auto& p : poses) {
    fcl::Transform3d t = fcl::Transform3d::Identity();
    t.linear() = fcl::Quaterniond(p[6], p[3], p[4], p[5]).toRotationMatrix();
    t.translation() = fcl::Vector3d(p[0], p[1], p[2]);
    tf.push_back(t);
  }
  size_t hits = 0;
  auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < rounds; ++r) {
    for (auto& t : tf) {
      rob.setTransform(t);
      rob.computeAABB();
      fcl::CollisionRequestd req;
      fcl::CollisionResultd res;
      hits += fcl::collide(&rob, &env, req, res) > 0;
    }
  }
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%.0f %zu\n", tf.size() * rounds / s, hits / rounds);
}
