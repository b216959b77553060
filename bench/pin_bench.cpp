// Pinocchio C++: tool pose + frame Jacobian (LOCAL_WORLD_ALIGNED) of one arm, ns per call.
// The model is read from a text file written by bench/run.py (no URDF parser needed):
//   line 1: njoints
//   per joint: kind parent R(9, row-major) p(3) axis(3)
//     kind: RX RY RZ (aligned revolute, as Pinocchio's URDF parser makes them), R (unaligned),
//     UX UY UZ U (unbounded), PX PY PZ P (prismatic)
//   last line: parent_joint R(9) p(3)  (the tool frame)
// usage: pin_bench MODEL_FILE PATH ROUNDS CALLS  -> prints "<round> <ns per call>"
// PATH is one of Pinocchio's documented ways to get the pose and the frame Jacobian:
//   fk-frame     forwardKinematics + updateFramePlacement + computeFrameJacobian(q) (the
//                forward pass runs twice: computeFrameJacobian recomputes the chain)
//   joint-jac    computeJointJacobians(q) + getFrameJacobian (which also sets data.oMf[frame])
//   frame-jac    computeFrameJacobian(q, LOCAL_WORLD_ALIGNED) alone: one forward pass over the
//                frame's supporting joints, which also sets data.oMf[frame]
// Each call is one non-inlined function (pin_tool_pose), so callgrind can count it alone.
// Built without PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION, the algorithms are instantiated in
// this file and compiled with this file's flags (the same as the C side's).
#include <pinocchio/multibody.hpp>

#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

typedef Eigen::Matrix<double, 6, Eigen::Dynamic> Jacobian;

static pinocchio::SE3 read_se3(std::istream& in) {
  Eigen::Matrix3d R; Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i) for (int j = 0; j < 3; ++j) in >> R(i, j);
  in >> p[0] >> p[1] >> p[2];
  return pinocchio::SE3(R, p);
}

enum Path { FK_FRAME, JOINT_JAC, FRAME_JAC };

// One call of the chosen path: the tool pose is data.oMf[fid] afterwards, the Jacobian J.
extern "C" __attribute__((noinline)) void pin_tool_pose(int path, const pinocchio::Model* model,
                                                        pinocchio::Data* data,
                                                        const Eigen::VectorXd* q,
                                                        pinocchio::FrameIndex fid, Jacobian* J) {
  switch (path) {
  case FK_FRAME:
    pinocchio::forwardKinematics(*model, *data, *q);
    pinocchio::updateFramePlacement(*model, *data, fid);
    pinocchio::computeFrameJacobian(*model, *data, *q, fid, pinocchio::LOCAL_WORLD_ALIGNED, *J);
    break;
  case JOINT_JAC:
    pinocchio::computeJointJacobians(*model, *data, *q);
    pinocchio::getFrameJacobian(*model, *data, fid, pinocchio::LOCAL_WORLD_ALIGNED, *J);
    break;
  default:
    pinocchio::computeFrameJacobian(*model, *data, *q, fid, pinocchio::LOCAL_WORLD_ALIGNED, *J);
    break;
  }
}

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: pin_bench MODEL fk-frame|joint-jac|frame-jac ROUNDS CALLS\n");
    return 2;
  }
  int path;
  if (std::strcmp(argv[2], "fk-frame") == 0) path = FK_FRAME;
  else if (std::strcmp(argv[2], "joint-jac") == 0) path = JOINT_JAC;
  else if (std::strcmp(argv[2], "frame-jac") == 0) path = FRAME_JAC;
  else { std::fprintf(stderr, "pin_bench: unknown path %s\n", argv[2]); return 2; }
  std::ifstream in(argv[1]);
  int nj = 0; in >> nj;
  pinocchio::Model model;
  for (int j = 0; j < nj; ++j) {
    std::string kind; int parent; in >> kind >> parent;
    pinocchio::SE3 M = read_se3(in);
    Eigen::Vector3d a; in >> a[0] >> a[1] >> a[2];
    std::string name = "j" + std::to_string(j + 1);
    if (kind == "RX") model.addJoint(parent, pinocchio::JointModelRX(), M, name);
    else if (kind == "RY") model.addJoint(parent, pinocchio::JointModelRY(), M, name);
    else if (kind == "RZ") model.addJoint(parent, pinocchio::JointModelRZ(), M, name);
    else if (kind == "R") model.addJoint(parent, pinocchio::JointModelRevoluteUnaligned(a), M, name);
    else if (kind == "UX") model.addJoint(parent, pinocchio::JointModelRUBX(), M, name);
    else if (kind == "UY") model.addJoint(parent, pinocchio::JointModelRUBY(), M, name);
    else if (kind == "UZ") model.addJoint(parent, pinocchio::JointModelRUBZ(), M, name);
    else if (kind == "U") model.addJoint(parent, pinocchio::JointModelRevoluteUnboundedUnaligned(a), M, name);
    else if (kind == "PX") model.addJoint(parent, pinocchio::JointModelPX(), M, name);
    else if (kind == "PY") model.addJoint(parent, pinocchio::JointModelPY(), M, name);
    else if (kind == "PZ") model.addJoint(parent, pinocchio::JointModelPZ(), M, name);
    else model.addJoint(parent, pinocchio::JointModelPrismaticUnaligned(a), M, name);
  }
  int tool_parent; in >> tool_parent;
  pinocchio::SE3 Mt = read_se3(in);
  auto fid = model.addFrame(pinocchio::Frame("tool", tool_parent, 0, Mt, pinocchio::OP_FRAME));
  pinocchio::Data data(model);
  Eigen::VectorXd q = pinocchio::neutral(model);
  Jacobian J(6, model.nv);
  J.setZero();  // as the documentation asks; every path writes the columns of the chain
  int rounds = std::atoi(argv[3]), calls = std::atoi(argv[4]);
  double sink = 0;
  for (int r = 0; r < rounds; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < calls; ++k) {
      for (int i = 0; i < model.nq; ++i) q[i] = 0.001 * ((k + 7 * i) % 1000) - 0.5;
      pin_tool_pose(path, &model, &data, &q, fid, &J);
      sink += data.oMf[fid].translation()[0] + J(0, 5);
    }
    auto t1 = std::chrono::steady_clock::now();
    std::printf("%d %.2f\n", r, std::chrono::duration<double, std::nano>(t1 - t0).count() / calls);
  }
  std::fprintf(stderr, "checksum %g\n", sink);
  return 0;
}
