// The dofs' motion axes against MuJoCo's own Jacobians: for every joint type (free, ball, slide,
// hinges off their body's origin and about a tilted axis), at random poses, axis x (p - anchor)
// or axis must be the column mj_jacSite gives after mj_comPos.
#include <Eigen/Geometry>
#include <fstream>
#include <random>

#include "motion_axes.hpp"
#include "test_support.hpp"

namespace kinefit {
namespace {

const char* kEveryJointType = R"(<mujoco>
  <worldbody>
    <body name="root" pos="0.1 0.2 1">
      <freejoint/>
      <geom size="0.05"/>
      <site name="at_root" pos="0.03 -0.02 0.01"/>
      <body name="ball" pos="0 0 -0.3">
        <joint name="ball" type="ball" pos="0.02 0.01 0.05"/>
        <geom size="0.04"/>
        <body name="slide" pos="0.1 0 -0.2">
          <joint name="slide" type="slide" axis="0.3 0.4 0.5"/>
          <geom size="0.03"/>
          <body name="hinges" pos="0 0.1 -0.1" quat="0.9 0.1 0.3 0.2">
            <joint name="tilted" type="hinge" axis="0.2 -1 0.4" pos="0.03 0 0.02"/>
            <joint name="offset" type="hinge" axis="1 0 0" pos="0 -0.04 0.01"/>
            <geom size="0.02"/>
            <body name="welded" pos="0.05 0.05 -0.1">
              <geom size="0.01"/>
              <site name="at_tip" pos="0.01 0.02 -0.03"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>)";

class MotionAxesTest : public test::MujocoFixture {};

TEST_F(MotionAxesTest, AxesGiveMujocosSiteJacobiansForEveryJointType) {
  const std::string path = test::makeTempDir() + "/every_joint_type.xml";
  std::ofstream(path) << kEveryJointType;
  char error[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  ASSERT_NE(m, nullptr) << error;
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
}  // namespace kinefit
