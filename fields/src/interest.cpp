// Interest fields, group profiles, tour planning and leaders (paper, Section 3: E_I, eta, the
// dominant interest and the leader update).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "geometry.h"
#include "synmov/fields.h"

namespace synmov::fields {

using namespace detail;

namespace {

/// Largest subset DP the planner accepts (2^16 * 16 states).
constexpr int kMaxExactPlan = 16;
/// Time comparisons in the planner, seconds.
constexpr double kTimeEps = 1e-9;

double tour_time(const TourProblem& p, const std::vector<int>& order) {
  const int n = int(p.score.size());
  double t = 0;
  int prev = n;
  for (int v : order) {
    t += p.travel[prev][v] + p.dwell[v];
    prev = v;
  }
  return t + p.travel[prev][n];
}

}  // namespace

std::vector<double> initial_interest(const Scene& scene, const VisitorGroup& group,
                                     const InterestParams& params) {
  std::vector<double> eta(scene.exhibits.size(), 0.0);
  for (std::size_t i = 0; i < scene.exhibits.size(); ++i) {
    if (group.tastes.empty()) {
      eta[i] = params.default_interest;
      continue;
    }
    double best = 0.0;
    for (const std::string& label : scene.exhibits[i].labels) {
      const auto it = group.tastes.find(label);
      if (it != group.tastes.end() && std::isfinite(it->second)) best = std::max(best, it->second);
    }
    eta[i] = std::clamp(best, 0.0, 1.0);
  }
  return eta;
}

MuseumFields::MuseumFields(const Scene& scene, const GridOptions& grid_options,
                           const FieldOptions& field_options, const FieldProgress& progress) {
  const std::string name = scene.source.empty() ? scene.name : scene.source;
  grid_ = std::make_shared<FloorGrid>(scene.plan, scene.exhibits, grid_options, name);
  const std::size_t total = scene.exhibits.size() + grid_->doors().size();
  for (std::size_t i = 0; i < scene.exhibits.size(); ++i) {
    exhibit_fields_.push_back(
        DistanceField::compute(grid_, exhibit_source(*grid_, i), field_options));
    if (progress) progress(exhibit_fields_.size(), total);
  }
  for (std::size_t d = 0; d < grid_->doors().size(); ++d) {
    door_fields_.push_back(DistanceField::compute(grid_, door_source(*grid_, d), field_options));
    if (progress) progress(exhibit_fields_.size() + door_fields_.size(), total);
  }
  // Every exhibit must be reachable from the first door (or from exhibit 0).
  if (exhibit_fields_.empty()) return;
  const glm::dvec2 ref =
      door_fields_.empty() ? exhibit_fields_[0].source().stand : door_fields_[0].source().stand;
  const std::string from = door_fields_.empty() ? "exhibit '" + scene.exhibits[0].id + "'"
                                                : "door '" + grid_->doors()[0].id + "'";
  for (std::size_t i = 0; i < exhibit_fields_.size(); ++i)
    if (!std::isfinite(exhibit_fields_[i].distance_at(ref)))
      throw SceneError(name, "/exhibits/" + std::to_string(i),
                       "exhibit '" + scene.exhibits[i].id + "' cannot be reached from " + from +
                           " (is its room closed, with no door?)");
}

int MuseumFields::find_door(std::string_view id) const {
  for (std::size_t d = 0; d < grid_->doors().size(); ++d)
    if (grid_->doors()[d].id == id) return int(d);
  return -1;
}

double MuseumFields::interest(std::size_t i, double eta, glm::dvec2 p) const {
  const DistanceField& f = exhibit_fields_[i];
  const double d = f.distance_at(p);
  if (!std::isfinite(d)) return 0.0;
  return eta / (1.0 + d) * f.lambda_at(p);
}

glm::dvec2 MuseumFields::interest_gradient(std::size_t i, double eta, glm::dvec2 p) const {
  const DistanceField& f = exhibit_fields_[i];
  const double d = f.distance_at(p);
  if (!std::isfinite(d)) return glm::dvec2(0.0);
  return -eta * f.lambda_at(p) / ((1.0 + d) * (1.0 + d)) * f.gradient_at(p);
}

int MuseumFields::dominant(std::span<const double> eta, glm::dvec2 p, double done_threshold) const {
  int best = -1;
  double best_e = 0.0;
  for (std::size_t i = 0; i < exhibit_fields_.size() && i < eta.size(); ++i) {
    if (!(eta[i] > done_threshold)) continue;
    const double e = interest(i, eta[i], p);
    if (e > best_e) {
      best_e = e;
      best = int(i);
    }
  }
  return best;
}

TourPlan plan_tour(const TourProblem& p, int exact_limit) {
  const int n = int(p.score.size());
  if (int(p.dwell.size()) != n || int(p.travel.size()) != n + 1)
    throw Error("fields: tour problem needs n scores, n dwell times and an (n+1)^2 travel table");
  for (const auto& row : p.travel)
    if (int(row.size()) != n + 1) throw Error("fields: tour travel table must be (n+1) x (n+1)");
  std::vector<int> cand;
  for (int i = 0; i < n; ++i)
    if (p.score[i] > 0 && std::isfinite(p.travel[n][i]) && std::isfinite(p.travel[i][n]))
      cand.push_back(i);
  const int m = int(cand.size());
  TourPlan plan;
  plan.time = tour_time(p, {});
  exact_limit = std::min(exact_limit, kMaxExactPlan);
  if (m <= exact_limit) {
    plan.exact = true;
    const std::size_t S = std::size_t(1) << m;
    std::vector<double> dp(S * m, kInf);
    std::vector<std::int8_t> par(S * m, -1);
    for (int k = 0; k < m; ++k)
      dp[(std::size_t(1) << k) * m + k] = p.travel[n][cand[k]] + p.dwell[cand[k]];
    double best_score = 0, best_time = plan.time;
    std::size_t best_mask = 0;
    int best_last = -1;
    for (std::size_t mask = 1; mask < S; ++mask) {
      double sc = 0;
      for (int k = 0; k < m; ++k)
        if (mask >> k & 1) sc += p.score[cand[k]];
      for (int last = 0; last < m; ++last) {
        const double t = dp[mask * m + last];
        if (!std::isfinite(t) || t > p.budget) continue;
        const double total = t + p.travel[cand[last]][n];
        if (total <= p.budget + kTimeEps &&
            (sc > best_score + kTimeEps ||
             (std::abs(sc - best_score) <= kTimeEps && total < best_time - kTimeEps))) {
          best_score = sc;
          best_time = total;
          best_mask = mask;
          best_last = last;
        }
        for (int next = 0; next < m; ++next) {
          if (mask >> next & 1) continue;
          const double v = t + p.travel[cand[last]][cand[next]] + p.dwell[cand[next]];
          const std::size_t nm = mask | (std::size_t(1) << next);
          if (v < dp[nm * m + next] - kTimeEps) {
            dp[nm * m + next] = v;
            par[nm * m + next] = std::int8_t(last);
          }
        }
      }
    }
    std::vector<int> rev;
    std::size_t mask = best_mask;
    int last = best_last;
    while (last >= 0) {
      rev.push_back(cand[last]);
      const int prev = par[mask * m + last];
      mask &= ~(std::size_t(1) << last);
      last = prev;
    }
    plan.order.assign(rev.rbegin(), rev.rend());
  } else {
    // Greedy best score-per-added-second insertion, then 2-opt, repeated until nothing fits.
    std::vector<bool> used(n, false);
    std::vector<int>& order = plan.order;
    for (bool grew = true; grew;) {
      grew = false;
      for (;;) {
        const double now = tour_time(p, order);
        double best_ratio = -1;
        int bv = -1;
        std::size_t bpos = 0;
        for (int v : cand) {
          if (used[v]) continue;
          for (std::size_t pos = 0; pos <= order.size(); ++pos) {
            const int prev = pos == 0 ? n : order[pos - 1];
            const int next = pos == order.size() ? n : order[pos];
            const double added =
                p.travel[prev][v] + p.dwell[v] + p.travel[v][next] - p.travel[prev][next];
            if (now + added > p.budget + kTimeEps) continue;
            const double ratio = p.score[v] / std::max(added, 1e-9);
            if (ratio > best_ratio) {
              best_ratio = ratio;
              bv = v;
              bpos = pos;
            }
          }
        }
        if (bv < 0) break;
        order.insert(order.begin() + std::ptrdiff_t(bpos), bv);
        used[bv] = true;
        grew = true;
      }
      for (bool improved = true; improved;) {
        improved = false;
        for (std::size_t a = 0; a + 1 < order.size(); ++a)
          for (std::size_t b = a + 1; b < order.size(); ++b) {
            std::vector<int> alt = order;
            std::reverse(alt.begin() + std::ptrdiff_t(a), alt.begin() + std::ptrdiff_t(b) + 1);
            if (tour_time(p, alt) < tour_time(p, order) - kTimeEps) {
              order = alt;
              improved = true;
            }
          }
      }
    }
  }
  plan.time = tour_time(p, plan.order);
  plan.score = 0;
  for (int v : plan.order) plan.score += p.score[v];
  return plan;
}

Leader::Leader(const MuseumFields& fields, const Scene& scene, const VisitorGroup& group,
               const InterestParams& params, std::optional<glm::dvec2> start)
    : fields_(&fields), group_(group), params_(params) {
  const std::string name = scene.source.empty() ? scene.name : scene.source;
  std::string path = "/groups";
  for (std::size_t g = 0; g < scene.groups.size(); ++g)
    if (scene.groups[g].id == group.id) path = "/groups/" + std::to_string(g);
  if (!(group.speed > 0) || !std::isfinite(group.speed))
    throw SceneError(name, path + "/speed", "group '" + group.id + "' speed must be > 0 m/s");
  if (!group.entry_door.empty()) {
    exit_door_ = fields.find_door(group.entry_door);
    if (exit_door_ < 0)
      throw SceneError(
          name, path + "/entry_door",
          "group '" + group.id + "' enters by unknown door '" + group.entry_door + "'");
  }
  if (start) {
    x_ = *start;
  } else if (exit_door_ >= 0) {
    x_ = fields.door_field(std::size_t(exit_door_)).source().stand;
  } else {
    throw SceneError(name, path + "/entry_door",
                     "group '" + group.id + "' has no entry door to start from");
  }
  if (!fields.grid().is_free_point(x_))
    throw Error("fields: leader of group '" + group.id + "' starts outside the free floor");
  eta_ = initial_interest(scene, group, params);
  eta_.resize(fields.exhibit_count(), 0.0);
  // The group's key uses a basis one decimal digit short of FNV's (1469598103934665603 for
  // 14695981039346656037): frozen, as every leader's rates and so every trajectory depend on it.
  constexpr std::uint64_t kLeaderKeyBasis = 1469598103934665603ull;
  RandomStream rs(scene.seed, fnv1a(group.id, kLeaderKeyBasis), StreamPurpose::LeaderTaste);
  rate_.resize(eta_.size());
  for (double& r : rate_)
    r = params.fruition_rate * (1.0 + params.rate_jitter * (2.0 * rs.uniform() - 1.0));
  t_ = t0_ = group.entry_time;

  if (group.strategy == VisitStrategy::Planned) {
    const int n = int(eta_.size());
    TourProblem prob;
    prob.score = eta_;
    prob.dwell.resize(n);
    prob.travel.assign(n + 1, std::vector<double>(n + 1, 0.0));
    prob.budget = group.time_budget;
    const double enjoy = det::exp(-params.stop_distance * params.stop_distance /
                                  (2.0 * params.sigma * params.sigma));
    std::vector<glm::dvec2> at(n + 1);
    for (int i = 0; i < n; ++i) at[i] = fields.exhibit_field(i).source().stand;
    at[n] = x_;
    for (int i = 0; i < n; ++i) {
      prob.dwell[i] = std::max(0.0, eta_[i] - params.done_threshold) / (rate_[i] * enjoy);
      if (!(eta_[i] > params.done_threshold)) prob.score[i] = 0;
      for (int a = 0; a <= n; ++a)
        if (a != i) prob.travel[a][i] = fields.exhibit_field(i).distance_at(at[a]) / group.speed;
      prob.travel[i][n] =
          exit_door_ >= 0
              ? fields.door_field(std::size_t(exit_door_)).distance_at(at[i]) / group.speed
              : 0.0;
    }
    plan_ = plan_tour(prob, params.exact_plan_limit);
  }
  choose_target();
}

void Leader::choose_target() {
  if (mode_ != LeaderMode::Visiting) {
    dominant_ = -1;
    return;
  }
  if (group_.strategy == VisitStrategy::Planned) {
    while (plan_pos_ < plan_.order.size() &&
           !(eta_[plan_.order[plan_pos_]] > params_.done_threshold))
      ++plan_pos_;
    dominant_ = plan_pos_ < plan_.order.size() ? plan_.order[plan_pos_] : -1;
  } else {
    const int best = fields_->dominant(eta_, x_, params_.done_threshold);
    const int cur = dominant_;
    if (best >= 0 && cur >= 0 && cur != best && eta_[cur] > params_.done_threshold &&
        fields_->interest(best, eta_[best], x_) <=
            (1.0 + params_.switch_margin) * fields_->interest(cur, eta_[cur], x_)) {
      dominant_ = cur;  // hysteresis: not enough of a difference to turn
    } else {
      dominant_ = best;
    }
  }
  if (dominant_ < 0) mode_ = LeaderMode::Exiting;
}

void Leader::step(double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) throw Error("fields: leader time step must be > 0 s");
  if (mode_ == LeaderMode::Left) {
    t_ += dt;
    return;
  }
  // Experience accumulation at the current position (every exhibit in range is enjoyed).
  const double s2 = 2.0 * params_.sigma * params_.sigma;
  for (std::size_t i = 0; i < eta_.size(); ++i) {
    const double d = fields_->exhibit_field(i).distance_at(x_);
    if (!std::isfinite(d)) continue;
    eta_[i] = std::max(0.0, eta_[i] - rate_[i] * det::exp(-d * d / s2) * dt);
  }
  const double step = group_.speed * dt;
  if (mode_ == LeaderMode::Visiting && group_.strategy != VisitStrategy::Casual &&
      exit_door_ >= 0) {
    const double de = fields_->door_field(std::size_t(exit_door_)).distance_at(x_);
    if ((t_ - t0_) + de / group_.speed >= group_.time_budget) mode_ = LeaderMode::Exiting;
  }
  choose_target();
  if (mode_ == LeaderMode::Exiting) {
    if (exit_door_ < 0) {
      mode_ = LeaderMode::Left;
    } else {
      const DistanceField& f = fields_->door_field(std::size_t(exit_door_));
      if (f.distance_at(x_) <= params_.exit_distance) {
        mode_ = LeaderMode::Left;
      } else {
        x_ = descend(f, x_, step);
      }
    }
  } else {
    const DistanceField& f = fields_->exhibit_field(std::size_t(dominant_));
    if (f.distance_at(x_) > params_.stop_distance) x_ = descend(f, x_, step);
  }
  t_ += dt;
}

void Leader::save_state(BinaryWriter& w) const {
  w.f64s(eta_);
  w.f64(t_);
  w.vec2(x_);
  w.i32(dominant_);
  w.u8(std::uint8_t(mode_));
  w.u64(plan_pos_);
}

void Leader::load_state(BinaryReader& r) {
  std::size_t at = r.offset();
  std::vector<double> eta = r.f64s("leader interest");
  if (eta.size() != eta_.size())
    r.fail("leader of group '" + group_.id + "' has " + std::to_string(eta.size()) +
               " interests, the scene " + std::to_string(eta_.size()) + " exhibits",
           at);
  const double t = r.f64("leader time");
  const glm::dvec2 x = r.vec2("leader position");
  at = r.offset();
  const int dominant = r.i32("leader dominant exhibit");
  if (dominant < -1 || dominant >= int(eta_.size()))
    r.fail("leader dominant exhibit " + std::to_string(dominant) + " is out of range", at);
  at = r.offset();
  const std::uint8_t mode = r.u8("leader mode");
  if (mode > std::uint8_t(LeaderMode::Left))
    r.fail("leader mode " + std::to_string(mode) + " is not a mode", at);
  at = r.offset();
  const std::uint64_t pos = r.u64("leader tour position");
  if (pos > plan_.order.size())
    r.fail("leader tour position " + std::to_string(pos) + " is past its tour", at);
  if (!std::isfinite(t) || !std::isfinite(x.x) || !std::isfinite(x.y))
    r.fail("leader time or position is not finite", at);
  if (LeaderMode(mode) == LeaderMode::Visiting && dominant < 0)
    r.fail("a visiting leader has no dominant exhibit", at);
  eta_ = std::move(eta);
  t_ = t;
  x_ = x;
  dominant_ = dominant;
  mode_ = LeaderMode(mode);
  plan_pos_ = std::size_t(pos);
}

std::vector<LeaderSample> simulate_leader(const MuseumFields& fields, const Scene& scene,
                                          const VisitorGroup& group, double duration, double dt,
                                          const InterestParams& params) {
  if (!(dt > 0) || !std::isfinite(dt)) throw Error("fields: leader time step must be > 0 s");
  if (!(duration >= 0) || !std::isfinite(duration))
    throw Error("fields: leader duration must be >= 0 s");
  Leader leader(fields, scene, group, params);
  std::vector<LeaderSample> out;
  out.push_back({leader.time(), leader.position(), leader.dominant(), leader.mode()});
  const auto steps = std::int64_t(std::floor(duration / dt + 1e-9));
  for (std::int64_t k = 0; k < steps && leader.mode() != LeaderMode::Left; ++k) {
    leader.step(dt);
    out.push_back({leader.time(), leader.position(), leader.dominant(), leader.mode()});
  }
  return out;
}

}  // namespace synmov::fields
