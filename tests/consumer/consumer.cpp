// Fits a keypoint file with an installed kinefit, through its public headers alone, and writes
// the fit's files: consumer MODEL KEYPOINTS OUT.
#include <kinefit/kinefit.hpp>

#include <iostream>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: consumer MODEL KEYPOINTS OUT\n";
    return 2;
  }
  try {
    const kinefit::Model model = kinefit::Model::load(argv[1], "h36m17");
    const kinefit::KeypointInput input = kinefit::readKeypoints(model, argv[2]);
    kinefit::FitOptions options;
    options.ground = kinefit::parseGround("0");
    const kinefit::FitResult result = kinefit::fit(model, input.keypoints, options);
    kinefit::writeFitOutputs(argv[3], result);
    std::cout << "kinefit " << kinefit::version() << ": " << result.qpos.rows() << " frames x " << model.nq()
              << " qpos, mean link error " << result.report["totals"]["mean_link_angle_deg"].get<double>()
              << " deg\n";
  } catch (const kinefit::Error& e) {
    std::cerr << "consumer: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
