// The dofs' motion axes against MuJoCo's own Jacobians: for every joint type (free, ball, slide,
// hinges off their body's origin and about a tilted axis), at random poses, axis x (p - anchor)
// or axis must be the column mj_jacSite gives after mj_comPos.
#include <Eigen/Geometry>
#include <random>

#include "model/motion_axes.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {


class MotionAxesTest : public test::MujocoFixture {};

TEST_F(MotionAxesTest, AxesGiveMujocosSiteJacobiansForEveryJointType) {
  mjModel* m = test::loadMjcfText(test::kEveryJointTypeMjcf);
  ASSERT_NE(m, nullptr);
  mjData* d = mj_makeData(m);
  std::vector<int> dofs(m->nv);
  for (int dof = 0; dof < m->nv; ++dof) dofs[dof] = dof;
  Eigen::Matrix3Xd axis = Eigen::Matrix3Xd::Zero(3, m->nv), anchor = Eigen::Matrix3Xd::Zero(3, m->nv);
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jac(3, m->nv);
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 0.7);
  int turning = 0;
  for (int dof = 0; dof < m->nv; ++dof) turning += dofTurns(m, dof);
  EXPECT_EQ(turning, 3 + 3 + 2);  // the free joint's and the ball's rotations, the two hinges
  for (int trial = 0; trial < 20; ++trial) {
    for (int i = 0; i < m->nq; ++i) d->qpos[i] = normal(rng);
    for (int j = 0; j < m->njnt; ++j) {
      const int type = m->jnt_type[j];
      if (type == mjJNT_FREE || type == mjJNT_BALL) {
        mju_normalize4(d->qpos + m->jnt_qposadr[j] + (type == mjJNT_FREE ? 3 : 0));
      }
    }
    mj_kinematics(m, d);
    mj_comPos(m, d);
    dofMotionAxes(m, d, dofs, &axis, &anchor);
    for (const char* name : {"at_root", "at_tip"}) {
      const int site = mj_name2id(m, mjOBJ_SITE, name);
      mj_jacSite(m, d, jac.data(), nullptr, site);
      const Eigen::Map<const Eigen::Vector3d> p(d->site_xpos + 3 * site);
      for (int dof = 0; dof < m->nv; ++dof) {
        if (jac.col(dof).isZero()) continue;  // not on this site's chain
        const Eigen::Vector3d column =
            dofTurns(m, dof) ? Eigen::Vector3d(axis.col(dof).cross(p - anchor.col(dof))) : Eigen::Vector3d(axis.col(dof));
        EXPECT_LT((column - jac.col(dof)).norm(), 1e-12) << name << " dof " << dof << " trial " << trial;
      }
    }
  }
  mj_deleteData(d);
  mj_deleteModel(m);
}

}  // namespace
}  // namespace kinefit::internal
