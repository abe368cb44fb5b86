// The k-d tree (internal/kd_tree.h) over nanoflann.
#include "internal/kd_tree.h"

#include <nanoflann.hpp>

namespace covgame::internal {
namespace {

// nanoflann's view of a Points vector.
struct PointCloud {
  const Points* points;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  double kdtree_get_pt(std::size_t idx, std::size_t dim) const {
    return (*points)[idx][static_cast<Eigen::Index>(dim)];
  }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;  // nanoflann computes the bounding box
  }
};

using Nanoflann =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloud>,
                                        PointCloud,
                                        2,
                                        std::uint32_t>;

}  // namespace

struct KdTree::Index {
  explicit Index(const Points& points)
      : cloud{&points}, tree(2, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kKdTreeLeafSize)) {
    tree.buildIndex();
  }
  PointCloud cloud;
  Nanoflann tree;
};

KdTree::KdTree(const Points& points) : index_(std::make_unique<Index>(points)) {}

KdTree::~KdTree() = default;

int KdTree::Nearest(const Vec2& q) const {
  std::uint32_t index = 0;
  double distance2 = 0.0;
  index_->tree.knnSearch(q.data(), 1, &index, &distance2);
  return static_cast<int>(index);
}

std::size_t KdTree::KNearest(const Vec2& q,
                             std::size_t k,
                             std::uint32_t* index,
                             double* distance2) const {
  return index_->tree.knnSearch(q.data(), k, index, distance2);
}

void KdTree::WithinRadius(const Vec2& q,
                          double radius2,
                          std::vector<std::pair<std::uint32_t, double>>& matches) const {
  nanoflann::SearchParams params;
  params.sorted = false;
  index_->tree.radiusSearch(q.data(), radius2, matches, params);
}

}  // namespace covgame::internal
