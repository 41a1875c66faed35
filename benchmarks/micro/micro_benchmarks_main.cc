// dcslam_micro_benchmarks: Google Benchmark runner of the hot paths. The
// benchmarks are registered explicitly (no static registrars) so they can
// share lazily built inputs owned here.
#include <benchmark/benchmark.h>

#include <exception>
#include <iostream>

#include "benchmarks/micro/micro_inputs.h"

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  try {
    dcslam::MicroInputs inputs{dcslam::MicroInputsOptions()};
    dcslam::RegisterFeatureBenchmarks(&inputs);
    dcslam::RegisterTrackingBenchmarks(&inputs);
    dcslam::RegisterOptimizationBenchmarks();
    benchmark::RunSpecifiedBenchmarks();
  } catch (const std::exception& e) {
    std::cerr << "dcslam_micro_benchmarks: " << e.what() << "\n";
    benchmark::Shutdown();
    return 1;
  }
  benchmark::Shutdown();
  return 0;
}
