#include "physics/contact_fit.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "kinefit/error.hpp"
#include "physics/ground.hpp"
#include "solve/link_loss.hpp"
#include "util/progress.hpp"

namespace kinefit::internal {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The fitted model with every geom's margin at least `margin`: MuJoCo then reports pairs closer
// than the margin as contacts with positive distance, so the terms see a contact coming.
std::shared_ptr<const Model> withContactMargin(const Model& fitted, double margin) {
  mjModel* copy = mj_copyModel(nullptr, fitted.mj.get());
  if (!copy) throw Error("contacts: could not copy the model " + fitted.mjcf_path);
  for (int g = 0; g < copy->ngeom; ++g) {
    copy->geom_margin[g] = std::max(copy->geom_margin[g], margin);
    copy->geom_gap[g] = 0;
  }
  auto model = std::make_shared<Model>(fitted);
  model->mj = std::shared_ptr<const mjModel>(copy, mj_deleteModel);
  return model;
}

// Columns: root rotation (body-frame tangent, as fitColumns), root translation, every scalar joint.
FitColumns contactColumns(const Model& model) {
  FitColumns columns;
  for (int k = 0; k < 3; ++k) {
    columns.dofs.push_back(model.root_dof + 3 + k);
    columns.qpos.push_back(-1);
    columns.lower.push_back(-kInfinity);
    columns.upper.push_back(kInfinity);
  }
  for (int k = 0; k < 3; ++k) {
    columns.dofs.push_back(model.root_dof + k);
    columns.qpos.push_back(model.root_qpos + k);
    columns.lower.push_back(-kInfinity);
    columns.upper.push_back(kInfinity);
  }
  for (const ScalarJoint& joint : model.scalar_joints) {
    columns.dofs.push_back(joint.dof);
    columns.qpos.push_back(joint.qpos);
    columns.lower.push_back(joint.lower);
    columns.upper.push_back(joint.upper);
  }
  return columns;
}

// A row n^T (J_body2(p) - J_body1(p)) over the columns; body 0 (the world) does not move.
void distanceRow(const ContactModel& model, ContactWorkspace& cws, const Eigen::Vector3d& normal,
                 const Eigen::Vector3d& point, int body1, int body2, double scale, int row) {
  const mjModel* m = model.model->mj.get();
  mjData* d = cws.ws.data.get();
  const FitColumns& columns = model.columns;
  cws.J.row(row).setZero();
  const int bodies[2] = {body1, body2};
  const double signs[2] = {-1, 1};
  for (int i = 0; i < 2; ++i) {
    if (bodies[i] <= 0) continue;
    mj_jac(m, d, cws.jac.data(), nullptr, point.data(), bodies[i]);
    for (int c = 0; c < columns.size(); ++c) {
      const int dof = columns.dofs[c];
      const double v = normal[0] * cws.jac(0, dof) + normal[1] * cws.jac(1, dof) + normal[2] * cws.jac(2, dof);
      cws.J(row, c) += signs[i] * scale * v;
    }
  }
}

// Two rows P J_body(point) of the horizontal motion of a point, P the floor's tangent axes.
void horizontalRows(const ContactModel& model, ContactWorkspace& cws, const Eigen::Vector3d& point, int body,
                    const Eigen::Vector3d axes[2], double scale, int row) {
  const mjModel* m = model.model->mj.get();
  mj_jac(m, cws.ws.data.get(), cws.jac.data(), nullptr, point.data(), body);
  for (int a = 0; a < 2; ++a) {
    for (int c = 0; c < model.columns.size(); ++c) {
      const int dof = model.columns.dofs[c];
      cws.J(row + a, c) =
          scale * (axes[a][0] * cws.jac(0, dof) + axes[a][1] * cws.jac(1, dof) + axes[a][2] * cws.jac(2, dof));
    }
  }
}

// Two unit vectors orthogonal to the floor normal and to each other.
void tangentAxes(const Eigen::Vector3d& normal, Eigen::Vector3d axes[2]) {
  const Eigen::Vector3d helper = std::abs(normal.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  axes[0] = normal.cross(helper).normalized();
  axes[1] = normal.cross(axes[0]);
}

Eigen::Vector3d geomCentre(const mjData* d, int geom) { return Eigen::Map<const Eigen::Vector3d>(d->geom_xpos + 3 * geom); }

bool movesWithBody(const mjModel* m, int geom) { return m->body_weldid[m->geom_bodyid[geom]] != 0; }

// The contact rows at cws.ws's kinematics (and, for self terms, contacts); with jacobians their
// Jacobian too. Returns 0.5 |r|^2.
double contactRows(const ContactModel& model, ContactWorkspace& cws, const ContactFrame& frame, bool jacobians) {
  const mjModel* m = model.model->mj.get();
  const mjData* d = cws.ws.data.get();
  const ContactFitOptions& o = model.options;
  cws.rows = cws.floor_rows = cws.self_rows = cws.stance_rows = 0;
  double cost = 0;
  const auto addRow = [&](double value) {
    cws.r[cws.rows] = value;
    cost += 0.5 * value * value;
    return cws.rows++;
  };
  if (o.floor && model.has_floor) {
    const double scale = std::sqrt(o.floor_weight);
    for (int g : model.body_geoms) {
      Eigen::Vector3d lowest;
      if (!geomLowestPoint(m, d, g, model.floor, &lowest)) continue;
      const double distance = model.floor.normal.dot(lowest) - model.floor.offset;
      if (distance >= o.clearance) continue;
      const int row = addRow(scale * (distance - o.clearance));
      ++cws.floor_rows;
      if (jacobians) distanceRow(model, cws, model.floor.normal, lowest, 0, m->geom_bodyid[g], scale, row);
    }
  }
  if (o.self) {
    const double scale = std::sqrt(o.self_weight);
    // One row per geom pair, from its deepest contact: a box that a capsule passes through gets
    // contacts with opposite normals, whose rows would cancel and pin it inside. mj_collision
    // writes the contacts of one pair next to each other.
    for (int i = 0; i < d->ncon;) {
      int deepest = i, next = i + 1;
      while (next < d->ncon && d->contact[next].geom1 == d->contact[i].geom1 &&
             d->contact[next].geom2 == d->contact[i].geom2) {
        if (d->contact[next].dist < d->contact[deepest].dist) deepest = next;
        ++next;
      }
      i = next;
      const mjContact& contact = d->contact[deepest];
      if (contact.dist >= o.clearance) continue;
      if (!movesWithBody(m, contact.geom1) || !movesWithBody(m, contact.geom2)) continue;
      const int row = addRow(scale * (contact.dist - o.clearance));
      ++cws.self_rows;
      if (jacobians) {
        const Eigen::Vector3d normal(contact.frame[0], contact.frame[1], contact.frame[2]);
        const Eigen::Vector3d point(contact.pos[0], contact.pos[1], contact.pos[2]);
        distanceRow(model, cws, normal, point, m->geom_bodyid[contact.geom1], m->geom_bodyid[contact.geom2], scale,
                    row);
      }
    }
  }
  if (o.stance && !frame.stance_geoms.empty()) {
    const double scale = std::sqrt(o.stance_weight);
    Eigen::Vector3d axes[2];
    tangentAxes(model.floor.normal, axes);
    for (size_t i = 0; i < frame.stance_geoms.size(); ++i) {
      const int g = frame.stance_geoms[i];
      const Eigen::Vector3d centre = geomCentre(d, g);
      const Eigen::Vector3d travel = centre - frame.stance_positions[i];
      const int row = addRow(scale * axes[0].dot(travel));
      addRow(scale * axes[1].dot(travel));
      cws.stance_rows += 2;
      if (jacobians) horizontalRows(model, cws, centre, m->geom_bodyid[g], axes, scale, row);
    }
  }
  return cost;
}

}  // namespace

ContactModel::ContactModel(std::shared_ptr<const Model> fitted, const PhysicsModel& physics,
                           const ContactFitOptions& options_)
    : options(options_) {
  if (!(options.clearance >= 0) || !(options.margin >= options.clearance)) {
    throw Error("contacts: the margin must be at least the clearance (>= 0)");
  }
  model = withContactMargin(*fitted, options.margin);
  columns = contactColumns(*model);
  floor = physics.floor;
  has_floor = physics.has_floor;
  body_geoms = physics.body_geoms;
  foot_geoms = physics.foot_geoms;
  foot_contact_tolerance = physics.foot_contact_tolerance;
  prior = Eigen::VectorXd::Constant(columns.size(), options.pose_weight);
  for (int c = 3; c < 6; ++c) prior[c] = options.position_weight;
}

ContactWorkspace::ContactWorkspace(const ContactModel& model)
    : ws(*model.model), links(*model.model, model.columns) {
  const mjModel* m = model.model->mj.get();
  const int columns = model.columns.size();
  const int max_rows = static_cast<int>(model.body_geoms.size()) + m->nconmax + 2 * static_cast<int>(model.foot_geoms.size());
  r = Eigen::VectorXd::Zero(max_rows);
  J = Eigen::MatrixXd::Zero(max_rows, columns);
  jac = RowJacobian::Zero(3, m->nv);
  hessian = system = Eigen::MatrixXd::Zero(columns, columns);
  factor = Eigen::LDLT<Eigen::MatrixXd>(columns);
  gradient = rhs = step = change = Eigen::VectorXd::Zero(columns);
  trial = Eigen::VectorXd::Zero(m->nq);
  held.assign(columns, 0);
}

double contactCost(const ContactModel& model, ContactWorkspace& cws, const ContactFrame& frame, const double* qpos,
                   bool jacobians) {
  const Model& fitted = *model.model;
  const mjModel* m = fitted.mj.get();
  Workspace& ws = cws.ws;
  ws.qpos = Eigen::Map<const Eigen::VectorXd>(qpos, m->nq);
  updateKinematics(fitted, ws);
  if (model.options.self) mj_collision(m, ws.data.get());
  const ResidualOptions plain;  // plain least squares, no pull to qpos0: the pulls below do that
  double cost = 0;
  if (frame.targets && !frame.targets->empty()) {
    if (jacobians) updateLinkJacobians(fitted, ws);
    cost += linkResiduals(fitted, ws, *frame.targets, model.columns, plain, jacobians ? &cws.links : nullptr);
  } else {
    cws.links.rows = 0;
  }
  cost += contactRows(model, cws, frame, jacobians);

  const int n = model.columns.size();
  if (jacobians) {
    const auto Jl = cws.links.J.topRows(cws.links.rows);
    const auto Jc = cws.J.topRows(cws.rows);
    // Only the lower triangle: it is all the LDLT reads, and half the products.
    cws.hessian.setZero();
    if (cws.links.rows > 0) cws.hessian.selfadjointView<Eigen::Lower>().rankUpdate(Jl.transpose());
    if (cws.rows > 0) cws.hessian.selfadjointView<Eigen::Lower>().rankUpdate(Jc.transpose());
    cws.gradient.noalias() = Jl.transpose() * cws.links.r.head(cws.links.rows);
    cws.gradient.noalias() += Jc.transpose() * cws.r.head(cws.rows);
  }
  // The pulls on the correction delta = qpos - fitted: towards none, and (correction_pull times
  // stronger) towards what the neighbouring frames' corrections make smooth. Pulling the pose
  // itself towards its neighbours would make the fit lag behind fast motion; pulling the
  // correction only makes it fade in and out smoothly.
  columnChange(fitted, model.columns, frame.fitted, qpos, cws.change.data());
  const double* target = frame.correction_target;
  for (int c = 0; c < n; ++c) {
    const double w = model.prior[c];
    const double delta = cws.change[c];
    const double jump = target ? delta - target[c] : 0.0;
    const bool root_position = c >= 3 && c < 6;
    const double ws_c =
        target ? frame.correction_pull * w * (root_position ? model.options.root_smoothing : 1.0) : 0.0;
    cost += 0.5 * w * delta * delta + 0.5 * ws_c * jump * jump;
    if (!jacobians) continue;
    cws.hessian(c, c) += w + ws_c;
    cws.gradient[c] += w * delta + ws_c * jump;
  }
  return cost;
}

namespace {

// Levenberg-Marquardt on one frame from *qpos; returns the iterations.
int solveContactFrame(const ContactModel& model, ContactWorkspace& cws, const ContactFrame& frame, double* qpos) {
  const int n = model.columns.size();
  const int nq = model.model->mj->nq;
  double cost = contactCost(model, cws, frame, qpos, true);
  double damping = 1e-4;
  int iterations = 0;
  while (iterations < model.options.max_iterations) {
    ++iterations;
    for (int c = 0; c < n; ++c) cws.held[c] = heldAtBound(model.columns, qpos, c, cws.gradient[c]);
    // Only the system of this iteration is damped; cws.hessian stays as built.
    bool accepted = false;
    double trial_cost = cost;
    // Marquardt's scaling, with a floor: the root position and unseen joints have almost no
    // curvature of their own, and the contact terms switch on and off between linearisations.
    const double floor_curvature = 1e-3 * cws.hessian.diagonal().mean() + 1e-12;
    for (int attempt = 0; attempt < 20 && !accepted; ++attempt) {
      cws.system = cws.hessian;
      cws.rhs = -cws.gradient;
      for (int c = 0; c < n; ++c) {
        cws.system(c, c) += damping * std::max(cws.system(c, c), floor_curvature);
        if (cws.held[c]) {
          cws.system.row(c).setZero();
          cws.system.col(c).setZero();
          cws.system(c, c) = 1;
          cws.rhs[c] = 0;
        }
      }
      cws.factor.compute(cws.system);
      cws.step = cws.factor.solve(cws.rhs);
      cws.trial = Eigen::Map<const Eigen::VectorXd>(qpos, nq);
      applyColumnStep(*model.model, model.columns, cws.step.data(), cws.trial.data());
      trial_cost = contactCost(model, cws, frame, cws.trial.data(), false);
      if (trial_cost < cost) {
        accepted = true;
      } else {
        damping *= 4;
      }
    }
    if (!accepted) break;
    std::copy(cws.trial.data(), cws.trial.data() + nq, qpos);
    const double decrease = cost - trial_cost;
    damping = std::max(1e-9, damping / 3);
    cost = contactCost(model, cws, frame, qpos, true);
    if (decrease <= model.options.tolerance * std::max(cost, 1e-12)) break;
  }
  return iterations;
}

// Foot geoms within the contact tolerance of the floor at d's kinematics.
void touchingFeet(const ContactModel& model, const mjData* d, std::vector<char>* touching) {
  const mjModel* m = model.model->mj.get();
  touching->assign(model.foot_geoms.size(), 0);
  if (!model.has_floor) return;
  for (size_t i = 0; i < model.foot_geoms.size(); ++i) {
    (*touching)[i] = geomPlaneDistance(m, d, model.foot_geoms[i], model.floor) <= model.foot_contact_tolerance;
  }
}


// The link directions of the fitted pose, for the links the keypoints of frame f show: the
// stage's data term then measures how far a correction turns the fitted links, so a frame that
// needs none keeps the fitted pose exactly whatever loss the fit minimised (the paper's mean
// angles or kinefit's least squares), and the link error to the keypoints grows by at most
// the turn.
void fittedTargets(const ContactModel& model, ContactWorkspace& cws, const KeypointSequence& keypoints, int f,
                   const double* fitted_qpos, FrameTargets* targets) {
  const Model& fitted = *model.model;
  observedTargets(fitted, keypoints, f, targets);
  cws.ws.qpos = Eigen::Map<const Eigen::VectorXd>(fitted_qpos, fitted.mj->nq);
  updateKinematics(fitted, cws.ws);
  const auto useFitted = [&](const std::vector<SiteLink>& links, std::vector<Eigen::Vector3d>& vectors,
                             std::vector<char>& present) {
    for (size_t i = 0; i < links.size(); ++i) {
      double length = 0;
      if (present[i] && !modelLinkVector(cws.ws, links[i], &vectors[i], &length)) present[i] = 0;
    }
  };
  useFitted(fitted.local_links, targets->local, targets->local_present);
  useFitted(fitted.global_links, targets->global, targets->global_present);
}

}  // namespace

ContactFitReport refineContacts(const ContactModel& model, ContactWorkspace& cws, const KeypointSequence& keypoints,
                                QposTrajectory* qpos, bool quiet, std::ostream& log) {
  const Model& fitted = *model.model;
  const mjModel* m = fitted.mj.get();
  const int nq = m->nq;
  if (qpos->cols() != nq) throw Error("contacts: the trajectory has " + std::to_string(qpos->cols()) + " columns, the model nq " + std::to_string(nq));
  if (keypoints.frames != qpos->rows()) {
    throw Error("contacts: " + std::to_string(qpos->rows()) + " fitted frames but " + std::to_string(keypoints.frames) +
                " keypoint frames");
  }
  const ContactFitOptions& options = model.options;
  const int frames = static_cast<int>(qpos->rows());
  const int n = model.columns.size();
  ContactFitReport report;
  report.frame_iterations.assign(frames, 0);
  const QposTrajectory original = *qpos;
  // Per frame, as last solved: its correction, how far the last solve moved it, its feet and
  // which terms it had.
  using Corrections = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Corrections corrections = Corrections::Zero(frames, n);
  std::vector<double> moved_by(frames, 0.0);
  std::vector<std::vector<char>> touching(frames);
  std::vector<std::vector<Eigen::Vector3d>> centres(frames, std::vector<Eigen::Vector3d>(model.foot_geoms.size()));
  std::vector<char> refined(frames, 0), floor_terms(frames, 0), self_terms(frames, 0), stance_terms(frames, 0);
  FrameTargets targets;
  ContactFrame frame;
  frame.targets = &targets;
  std::vector<char> touching_now;
  Eigen::VectorXd start(nq), target(n), rest(n), before(n);
  // Before sweeps the forward pass finds each frame's own least correction, so that the sweeps
  // start from corrections without the lagging tail of a one-sided pull.
  const bool forward_pull = options.max_sweeps == 0;
  // Solves frame f from start between the neighbours' corrections and feet (the frame before
  // only, or both), when a term is active there or force; records what it ends with.
  auto refineFrame = [&](int f, bool both_sides, bool force) {
    fittedTargets(model, cws, keypoints, f, original.row(f).data(), &targets);
    frame.fitted = original.row(f).data();
    int neighbours[2], count = 0;
    if (f > 0) neighbours[count++] = f - 1;
    if (both_sides && f + 1 < frames) neighbours[count++] = f + 1;
    // The pull's target: the weighted mean of what each term would have the correction be.
    double pull = 0;
    if (count > 0 && (both_sides || forward_pull)) {
      target.setZero();
      for (int k = 0; k < count; ++k) target += options.smooth_ratio * corrections.row(neighbours[k]).transpose();
      pull = count * options.smooth_ratio;
      if (both_sides) {
        // Each second difference a0 c0 + a1 c1 + a2 c2 over frames (k-2, k-1, k) that holds f:
        // weight a_i^2 towards -(the other two) / a_i.
        const double a[3] = {1, -2, 1};
        for (int k = f; k <= f + 2; ++k) {
          if (k - 2 < 0 || k >= frames) continue;
          const int i = f - (k - 2);
          rest.setZero();
          for (int j = 0; j < 3; ++j) {
            if (j != i) rest += a[j] * corrections.row(k - 2 + j).transpose();
          }
          target += options.acceleration_ratio * a[i] * a[i] * (-rest / a[i]);
          pull += options.acceleration_ratio * a[i] * a[i];
        }
      }
      target /= pull;
    }
    frame.correction_target = pull > 0 ? target.data() : nullptr;
    frame.correction_pull = pull;
    // Stance: foot geoms that touch in a neighbour and at the start.
    frame.stance_geoms.clear();
    frame.stance_positions.clear();
    contactCost(model, cws, frame, start.data(), false);
    touchingFeet(model, cws.ws.data.get(), &touching_now);
    if (options.stance) {
      for (int k = 0; k < count; ++k) {
        const int g = neighbours[k];
        for (size_t i = 0; i < model.foot_geoms.size(); ++i) {
          if (!touching[g][i] || !touching_now[i]) continue;
          frame.stance_geoms.push_back(model.foot_geoms[i]);
          frame.stance_positions.push_back(centres[g][i]);
        }
      }
    }
    const bool active = cws.floor_rows + cws.self_rows > 0 || !frame.stance_geoms.empty();
    double* row = qpos->row(f).data();
    if (active || force) {
      std::copy(start.data(), start.data() + nq, row);
      const int iterations = solveContactFrame(model, cws, frame, row);
      report.frame_iterations[f] += iterations;
      report.iterations += iterations;
      refined[f] = 1;
      contactCost(model, cws, frame, row, false);
      floor_terms[f] = cws.floor_rows > 0;
      self_terms[f] = cws.self_rows > 0;
      stance_terms[f] = !frame.stance_geoms.empty();
    } else {  // kept as it is: only its geom positions are needed, for its neighbours' stance
      cws.ws.qpos = qpos->row(f).transpose();
      updateKinematics(fitted, cws.ws);
    }
    before = corrections.row(f).transpose();
    columnChange(fitted, model.columns, original.row(f).data(), row, corrections.row(f).data());
    moved_by[f] = (corrections.row(f).transpose() - before).norm();
    touchingFeet(model, cws.ws.data.get(), &touching[f]);
    for (size_t i = 0; i < model.foot_geoms.size(); ++i) centres[f][i] = geomCentre(cws.ws.data.get(), model.foot_geoms[i]);
  };
  const auto started = std::chrono::steady_clock::now();
  Progress progress("contacts", frames, quiet, log);
  // The forward pass: each frame from the fitted pose carried along by the previous frame's
  // correction of the root position, which is what the pulls converge to when nothing else acts.
  for (int f = 0; f < frames; ++f) {
    start = original.row(f).transpose();
    if (f > 0) {
      for (int k = 0; k < 3; ++k) {
        start[fitted.root_qpos + k] += (*qpos)(f - 1, fitted.root_qpos + k) - original(f - 1, fitted.root_qpos + k);
      }
    }
    refineFrame(f, false, f > 0 && corrections.row(f - 1).norm() > options.changed);
    progress.update(f + 1);
  }
  progress.finish();
  const auto swept = std::chrono::steady_clock::now();
  // The sweeps, backwards first: each frame from where it is, between both neighbours, where a
  // correction within two frames of it moved (the second differences reach that far).
  std::vector<double> last_moved = moved_by;
  for (int sweep = 0; sweep < options.max_sweeps; ++sweep) {
    const bool backwards = sweep % 2 == 0;
    double largest = 0;
    for (int k = 0; k < frames; ++k) {
      const int f = backwards ? frames - 1 - k : k;
      bool nearby = false;
      for (int g = std::max(f - 2, 0); g <= std::min(f + 2, frames - 1) && !nearby; ++g) {
        nearby = std::max(last_moved[g], moved_by[g]) > options.sweep_tolerance;
      }
      moved_by[f] = 0;
      if (!nearby) continue;
      bool force = refined[f] != 0;
      if (f > 0) force = force || corrections.row(f - 1).norm() > options.changed;
      if (f + 1 < frames) force = force || corrections.row(f + 1).norm() > options.changed;
      start = qpos->row(f).transpose();
      refineFrame(f, true, force);
      largest = std::max(largest, moved_by[f]);
    }
    ++report.sweeps;
    last_moved = moved_by;
    if (largest <= options.sweep_tolerance) break;
  }
  const double sweep_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - swept).count();
  if (!quiet && options.max_sweeps > 0) {
    log << "contacts: " << report.sweeps << " sweep(s) of at most " << options.max_sweeps << " in " << sweep_seconds
        << " s\n";
  }
  for (int f = 0; f < frames; ++f) {
    report.frames_refined += refined[f];
    report.frames_with_floor_terms += floor_terms[f];
    report.frames_with_self_terms += self_terms[f];
    report.frames_with_stance += stance_terms[f];
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return report;
}

}  // namespace kinefit::internal
