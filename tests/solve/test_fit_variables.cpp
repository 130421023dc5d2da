// The fit's variables: the mapping to qpos and the chain rule of gradients through it.
#include <random>

#include "solve/fit_variables.hpp"
#include "model/layout.hpp"
#include "model/so3.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class FitVariablesTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model = test::loadH36m17Model("mjcf/kinepose_imvip22.xml");
  }
  std::shared_ptr<const Model> model;
};

TEST_F(FitVariablesTest, ZeroRotationAndTheJointValuesGiveTheStartBack) {
  const mjModel* m = model->mj.get();
  Eigen::VectorXd start = Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq);
  start.segment<4>(model->root_qpos + 3) = Eigen::Vector4d(0.5, 0.5, -0.5, 0.5);
  start[model->scalar_joints[3].qpos] = 0.7;
  std::vector<double> x(model->variableCount());
  qposToVariables(*model, start, x.data());
  Eigen::VectorXd back;
  variablesToQpos(*model, start, x.data(), &back);
  EXPECT_LT((back - start).norm(), 1e-15);
}

TEST_F(FitVariablesTest, StartOutsideARangeIsClampedIntoIt) {
  const mjModel* m = model->mj.get();
  Eigen::VectorXd start = Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq);
  const ScalarJoint& sj = model->scalar_joints[0];
  start[sj.qpos] = sj.upper + 1.0;
  std::vector<double> x(model->variableCount());
  qposToVariables(*model, start, x.data());
  EXPECT_DOUBLE_EQ(x[3], sj.upper);
}

TEST_F(FitVariablesTest, RootRotationVectorTurnsTheRootInItsBodyFrame) {
  const mjModel* m = model->mj.get();
  Eigen::VectorXd start = Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq);
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()));
  quaternionToWxyz(q0, start.data() + model->root_qpos + 3);
  std::vector<double> x(model->variableCount(), 0.0);
  qposToVariables(*model, start, x.data());
  x[2] = 0.3;  // about the body's z axis
  Eigen::VectorXd q;
  variablesToQpos(*model, start, x.data(), &q);
  const Eigen::Quaterniond expected = q0 * Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  EXPECT_LT(rotationAngle(quaternionFromWxyz(q.data() + model->root_qpos + 3).toRotationMatrix(),
                          expected.toRotationMatrix()),
            1e-12);
}

TEST_F(FitVariablesTest, ChainRuleMatchesFiniteDifferencesOfAFunctionOfQpos) {
  // f(q) = a . (root z axis) + sum_j b_j q_j has a known tangent gradient; pushing it through
  // tangentToVariableGradient must match central differences in the variables.
  const mjModel* m = model->mj.get();
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  Eigen::VectorXd start = Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq);
  start.segment<4>(model->root_qpos + 3) = Eigen::Vector4d(normal(rng), normal(rng), normal(rng), normal(rng)).normalized();
  const Eigen::Vector3d a(normal(rng), normal(rng), normal(rng));
  Eigen::VectorXd b(model->scalar_joints.size());
  for (Eigen::Index j = 0; j < b.size(); ++j) b[j] = normal(rng);

  auto f = [&](const Eigen::VectorXd& q) {
    const Eigen::Matrix3d r = quaternionFromWxyz(q.data() + model->root_qpos + 3).toRotationMatrix();
    double value = a.dot(r.col(2));
    for (size_t j = 0; j < model->scalar_joints.size(); ++j) value += b[j] * q[model->scalar_joints[j].qpos];
    return value;
  };
  std::vector<double> x(model->variableCount());
  qposToVariables(*model, start, x.data());
  x[0] = 0.5, x[1] = -0.8, x[2] = 1.1;  // far from zero, where Jr matters
  Eigen::VectorXd q;
  variablesToQpos(*model, start, x.data(), &q);

  // Tangent gradient: d/dw of a . R e_z with R -> R Exp(w) is (R^T a) x ... = e_z x (R^T a).
  const Eigen::Matrix3d r = quaternionFromWxyz(q.data() + model->root_qpos + 3).toRotationMatrix();
  Eigen::VectorXd grad_dof = Eigen::VectorXd::Zero(m->nv);
  grad_dof.segment<3>(model->root_dof + 3) = Eigen::Vector3d::UnitZ().cross(r.transpose() * a);
  for (size_t j = 0; j < model->scalar_joints.size(); ++j) grad_dof[model->scalar_joints[j].dof] = b[j];
  std::vector<double> analytic(x.size());
  tangentToVariableGradient(*model, x.data(), grad_dof, analytic.data());

  const double h = 1e-6;
  for (size_t i = 0; i < x.size(); ++i) {
    std::vector<double> xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    Eigen::VectorXd qp, qm;
    variablesToQpos(*model, start, xp.data(), &qp);
    variablesToQpos(*model, start, xm.data(), &qm);
    EXPECT_NEAR(analytic[i], (f(qp) - f(qm)) / (2 * h), 1e-7) << "variable " << i;
  }
}

}  // namespace
}  // namespace kinefit::internal
