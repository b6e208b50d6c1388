// SystemC 2.3 peer of tlm's `clocks` example (the kernel benchmark contract, docs/kernel-benchmarks.md):
// P thread processes; process p waits (p mod 7) + 1 ns, K times, counting an activation and
// adding p to a shared sum after each wait.
// stdout: end_ns=<simulated ns when the last process ends> activations=<P*K> sum=<K * sum of p>
// stderr: wall_s=<wall time of sc_start only> ... elab_s=<wall time of the sc_spawn loop>
#define SC_INCLUDE_DYNAMIC_PROCESSES
#include <systemc>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

std::uint64_t g_activations = 0;
std::uint64_t g_sum = 0;

void ticker(std::uint64_t p, std::uint64_t k) {
  const sc_core::sc_time dt(static_cast<double>(p % 7 + 1), sc_core::SC_NS);
  for (std::uint64_t i = 0; i < k; ++i) {
    sc_core::wait(dt);
    ++g_activations;
    g_sum += p;
  }
}

bool parse(const char* s, std::uint64_t* out) {
  char* end = nullptr;
  *out = std::strtoull(s, &end, 10);
  return *s != '\0' && *end == '\0';
}

}  // namespace

int sc_main(int argc, char* argv[]) {
  std::uint64_t procs = 10000, k = 100;
  if ((argc > 1 && !parse(argv[1], &procs)) || (argc > 2 && !parse(argv[2], &k))) {
    std::fprintf(stderr, "usage: clocks [PROCESSES] [ACTIVATIONS]\n");
    return 2;
  }
  auto e0 = std::chrono::steady_clock::now();
  for (std::uint64_t p = 0; p < procs; ++p) {
    sc_core::sc_spawn_options opts;
    sc_core::sc_spawn(sc_bind(&ticker, p, k), ("t" + std::to_string(p)).c_str(), &opts);
  }
  auto t0 = std::chrono::steady_clock::now();
  double elab = std::chrono::duration<double>(t0 - e0).count();
  sc_core::sc_start();
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("end_ns=%llu activations=%llu sum=%llu\n",
              static_cast<unsigned long long>(sc_core::sc_time_stamp().value() /
                                              sc_core::sc_time(1, sc_core::SC_NS).value()),
              static_cast<unsigned long long>(g_activations),
              static_cast<unsigned long long>(g_sum));
  std::fprintf(stderr, "wall_s=%.4f activations_per_s=%.0f ns_per_activation=%.1f elab_s=%.4f\n",
               wall, g_activations / wall, wall * 1e9 / (g_activations ? g_activations : 1), elab);
  return 0;
}
