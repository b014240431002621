#include "vision/grasp_planner.h"

#include <algorithm>
#include <cmath>

namespace mca::vision {

namespace {

constexpr double kAngleEps = 1e-9;

double cross(cv::Point2d a, cv::Point2d b) { return a.x * b.y - a.y * b.x; }
double angle_between(cv::Point2d a, cv::Point2d b) {
  return std::atan2(std::abs(cross(a, b)), a.dot(b));
}
cv::Point2d unit(cv::Point2d v) {
  double n = std::hypot(v.x, v.y);
  return n > 0 ? v * (1.0 / n) : v;
}

// Proper intersection of segments ab and cd (touching at the ends does not count).
bool segments_cross(cv::Point2d a, cv::Point2d b, cv::Point2d c, cv::Point2d d) {
  double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a), d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > 1e-12 && d2 < -1e-12) || (d1 < -1e-12 && d2 > 1e-12)) &&
         ((d3 > 1e-12 && d4 < -1e-12) || (d3 < -1e-12 && d4 > 1e-12));
}

// Whether the segment a-b runs inside the polygon (a, b on or inside its boundary).
bool inside_object(const std::vector<cv::Point2d>& P, cv::Point2d a, cv::Point2d b) {
  // shrink a little so that the end points on the boundary do not count as crossings
  cv::Point2d d = b - a;
  cv::Point2d a2 = a + 1e-6 * d, b2 = b - 1e-6 * d;
  for (size_t i = 0, j = P.size() - 1; i < P.size(); j = i++)
    if (segments_cross(a2, b2, P[j], P[i])) return false;
  return point_in_polygon(P, 0.5 * (a + b));
}

double line_point_distance(cv::Point2d a, cv::Point2d b, cv::Point2d q) {
  cv::Point2d d = b - a;
  double n = std::hypot(d.x, d.y);
  return n > 0 ? std::abs(cross(d, q - a)) / n : std::hypot(q.x - a.x, q.y - a.y);
}

double quality(double alpha, double theta, double d_com, double r) {
  double cone = alpha > 0 ? (alpha - theta) / alpha : 1.0;
  double com = 1.0 - std::min(1.0, d_com / r);
  return 0.5 * std::clamp(cone, 0.0, 1.0) + 0.5 * com;
}

bool intersect_lines(cv::Point2d p, cv::Point2d d, cv::Point2d q, cv::Point2d e, cv::Point2d& x) {
  double den = cross(d, e);
  if (std::abs(den) < 1e-12) return false;
  double t = cross(q - p, e) / den;
  x = p + t * d;
  return true;
}

// What the steps of plan_grasps share.
struct Planning {
  const ObjectFeatures& f;
  const PlannerParams& p;
  std::vector<GraspCandidate>& out;
  double alpha;  // half-angle of the friction cones, atan(mu)
  double r;      // sqrt(area / pi): the scale of d_com in the quality

  // Contact position k of `count` along region g, edge_margin away from its ends.
  cv::Point2d sample(const GraspRegion& g, int k, int count) const {
    double t = count == 1 ? 0.5 : p.edge_margin + (1 - 2 * p.edge_margin) * k / double(count - 1);
    return g.p0 + t * (g.p1 - g.p0);
  }
  // Keeps the best max_candidates grasps: appends while there is room, else replaces the
  // worst one kept when c is better.
  void consider(const GraspCandidate& c) {
    if (out.size() < p.max_candidates) {
      out.push_back(c);
      return;
    }
    auto worst = std::min_element(out.begin(), out.end(), [](auto& a, auto& b) { return a.quality < b.quality; });
    if (c.quality > worst->quality) *worst = c;
  }
};

// k = 2: for each pair of regions whose inward normals are within 2 alpha of opposed, cast
// the bisector direction from sample points of the first onto the second.
void plan_two_fingers(Planning& plan) {
  const auto& R = plan.f.regions;
  const size_t n = R.size();
  const double alpha = plan.alpha;
  const int m = std::max(1, plan.p.samples);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      const cv::Point2d ni = -R[i].normal, nj = -R[j].normal;  // inward
      // angle between n_i and -n_j: the grasp line can be inside both cones only if <= 2 alpha
      double theta2 = angle_between(ni, -nj);
      if (theta2 > 2 * alpha + kAngleEps) continue;
      cv::Point2d d = unit(ni - nj);  // bisector of n_i and -n_j: the best grasp direction
      double theta = std::max(angle_between(ni, d), angle_between(-nj, d));
      cv::Point2d ej = R[j].p1 - R[j].p0;
      double lenj = std::hypot(ej.x, ej.y);
      for (int k = 0; k < m; ++k) {
        cv::Point2d pi = plan.sample(R[i], k, m);
        // cast the ray pi + s d onto region j
        double den = cross(d, ej);
        if (std::abs(den) < 1e-12) continue;
        double s = cross(R[j].p0 - pi, ej) / den;
        double t = cross(R[j].p0 - pi, d) / den;
        if (s <= 0 || t < plan.p.edge_margin - 1e-12 || t > 1 - plan.p.edge_margin + 1e-12 || lenj <= 0) continue;
        cv::Point2d pj = pi + s * d;
        if (!inside_object(plan.f.polygon, pi, pj)) continue;
        GraspCandidate c;
        c.k = 2;
        c.points[0] = pi;
        c.points[1] = pj;
        c.regions[0] = int(i);
        c.regions[1] = int(j);
        c.focus = 0.5 * (pi + pj);
        c.theta = theta;
        c.com_distance = line_point_distance(pi, pj, plan.f.com);
        c.quality = quality(alpha, theta, c.com_distance, plan.r);
        plan.consider(c);
      }
    }
}

// k = 3, candidate foci: pairwise intersections of the normal lines and of the cone edges
// through the contact points. Returns how many were written to cand (at most 3 * 9).
int focus_candidates(const cv::Point2d (&pts)[3], const cv::Point2d (&nrm)[3], double alpha, cv::Point2d (&cand)[3 + 12 * 3]) {
  int nc = 0;
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  cv::Point2d dirs[3][3];
  for (int c = 0; c < 3; ++c) {
    cv::Point2d v = nrm[c];
    dirs[c][0] = v;
    dirs[c][1] = cv::Point2d(ca * v.x - sa * v.y, sa * v.x + ca * v.y);
    dirs[c][2] = cv::Point2d(ca * v.x + sa * v.y, -sa * v.x + ca * v.y);
  }
  for (int c = 0; c < 3; ++c)
    for (int c2 = c + 1; c2 < 3; ++c2)
      for (int u = 0; u < (alpha > 0 ? 3 : 1); ++u)
        for (int w = 0; w < (alpha > 0 ? 3 : 1); ++w) {
          cv::Point2d x;
          if (intersect_lines(pts[c], dirs[c][u], pts[c2], dirs[c2][w], x)) cand[nc++] = x;
        }
  return nc;
}

// k = 3: the largest angle between a finger force towards focus x and its inward normal, or
// a negative value when x is outside a friction cone (mu = 0: off a normal line) or when the
// three force directions do not positively span the plane.
double focus_theta(const cv::Point2d (&pts)[3], const cv::Point2d (&nrm)[3], double alpha, cv::Point2d x) {
  double worst = 0;
  cv::Point2d u3[3];
  for (int c = 0; c < 3; ++c) {
    cv::Point2d v = x - pts[c];
    double len = std::hypot(v.x, v.y);
    if (len < 1e-9) return -1;
    u3[c] = v * (1.0 / len);
    double th = angle_between(nrm[c], u3[c]);
    // concurrency for mu = 0 is checked on the distance of x from the normal line
    if (alpha == 0) {
      if (std::abs(cross(nrm[c], v)) > 1e-9 * std::max(1.0, len) || nrm[c].dot(v) <= 0) return -1;
      th = 0;
    } else if (th > alpha + kAngleEps) {
      return -1;
    }
    worst = std::max(worst, th);
  }
  // positive span: no half-plane holds all three directions
  for (int c = 0; c < 3; ++c) {
    cv::Point2d a1 = u3[(c + 1) % 3], a2 = u3[(c + 2) % 3];
    // u3[c] must lie strictly inside the cone opposite to a1, a2: -u3[c] between a1 and a2
    double s1 = cross(a1, -u3[c]), s2 = cross(-u3[c], a2), s3 = cross(a1, a2);
    if (!(s3 * s1 > 0 && s3 * s2 > 0)) return -1;
  }
  return worst;
}

// k = 3: one contact point on each of three regions; the grasp is valid when a force focus
// inside the object lies in all three cones with positively spanning force directions.
void consider_three(Planning& plan, const size_t (&reg)[3], const cv::Point2d (&pts)[3], const cv::Point2d (&nrm)[3]) {
  cv::Point2d cand[3 + 12 * 3];
  const int nc = focus_candidates(pts, nrm, plan.alpha, cand);
  double best_theta = 1e9;
  cv::Point2d best_x;
  for (int q = 0; q < nc; ++q) {
    const double worst = focus_theta(pts, nrm, plan.alpha, cand[q]);
    if (worst < 0) continue;
    if (worst < best_theta) {
      best_theta = worst;
      best_x = cand[q];
    }
  }
  if (best_theta > 1e8) return;
  if (!point_in_polygon(plan.f.polygon, best_x)) return;
  bool inside = true;
  for (int c = 0; c < 3 && inside; ++c) inside = inside_object(plan.f.polygon, pts[c], best_x);
  if (!inside) return;
  GraspCandidate g;
  g.k = 3;
  for (int c = 0; c < 3; ++c) {
    g.points[c] = pts[c];
    g.regions[c] = int(reg[c]);
  }
  g.focus = best_x;
  g.theta = best_theta;
  g.com_distance = std::hypot(best_x.x - plan.f.com.x, best_x.y - plan.f.com.y);
  g.quality = quality(plan.alpha, best_theta, g.com_distance, plan.r);
  plan.consider(g);
}

// k = 3: every triple of regions, with ceil(samples / 2) contact positions on each.
void plan_three_fingers(Planning& plan) {
  const auto& R = plan.f.regions;
  const size_t n = R.size();
  const int m = std::max(1, (plan.p.samples + 1) / 2);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      for (size_t l = j + 1; l < n; ++l) {
        const size_t reg[3] = {i, j, l};
        cv::Point2d nrm[3];
        for (int c = 0; c < 3; ++c) nrm[c] = -R[reg[c]].normal;
        // three inward normals must positively span the plane (or nothing can balance)
        for (int a = 0; a < m; ++a)
          for (int b = 0; b < m; ++b)
            for (int e = 0; e < m; ++e) {
              const cv::Point2d pts[3] = {plan.sample(R[i], a, m), plan.sample(R[j], b, m), plan.sample(R[l], e, m)};
              consider_three(plan, reg, pts, nrm);
            }
      }
}

}  // namespace

void plan_grasps(const ObjectFeatures& f, const PlannerParams& p, std::vector<GraspCandidate>& out) {
  out.clear();
  if (!f.found || f.regions.size() < size_t(p.fingers)) return;
  Planning planning{f, p, out, std::atan(std::max(0.0, p.mu)), std::sqrt(std::max(f.area, 1e-9) / 3.14159265358979323846)};
  if (p.fingers == 2) plan_two_fingers(planning);
  else if (p.fingers == 3) plan_three_fingers(planning);
  std::sort(out.begin(), out.end(), [](const GraspCandidate& a, const GraspCandidate& b) {
    if (a.quality != b.quality) return a.quality > b.quality;
    if (a.regions[0] != b.regions[0]) return a.regions[0] < b.regions[0];
    return a.points[0].x < b.points[0].x;
  });
}

}  // namespace mca::vision
