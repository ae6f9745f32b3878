// A triangle file of planscope-bench (three "x y z" rows a triangle) as FCL's BVHModel<OBBRSS>,
// the model OMPL.app's FCLStateValidityChecker builds.
#pragma once
#include <fcl/fcl.h>
#include <memory>
#include <string>

#include "rows.h"

using Model = fcl::BVHModel<fcl::OBBRSSd>;

inline std::shared_ptr<Model> model(const std::string& path) {
  auto r = rows(path);
  auto m = std::make_shared<Model>();
  m->beginModel();
  for (size_t i = 0; i + 2 < r.size(); i += 3)
    m->addTriangle(fcl::Vector3d(r[i][0], r[i][1], r[i][2]),
                   fcl::Vector3d(r[i + 1][0], r[i + 1][1], r[i + 1][2]),
                   fcl::Vector3d(r[i + 2][0], r[i + 2][1], r[i + 2][2]));
  m->endModel();
  m->computeLocalAABB();
  return m;
}
