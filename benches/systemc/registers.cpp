// SystemC 2.3 peer of tlm's `registers` example (the kernel benchmark contract,
// docs/kernel-benchmarks.md): a ring of N registers, each an SC_METHOD statically sensitive to
// the rising edge of one 10 ns clock (dont_initialize). Register i reads d, the signal of
// register i-1 (register 0 reads the last one's), and writes d * 2654435761 + i + 1 (64-bit,
// wrapping) to its own signal, element i of one sc_vector<sc_signal<uint64_t>> that every
// register reads and writes directly (as tlm's registers a SignalVec); with evaluate-update
// semantics every register reads the values of the previous edge. Register 0 counts the edges and calls sc_stop() at
// the CYCLES-th.
// stdout: end_ns=<simulated ns at the stop> edges=<edges counted> checksum=<wrapping sum of
//         every signal's final value>
// stderr: wall_s=<wall time of sc_start only> activations_per_s=...
#include <systemc>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

std::uint64_t g_cycles = 10000;

using Signals = sc_core::sc_vector<sc_core::sc_signal<std::uint64_t>>;

SC_MODULE(Register) {
  SC_HAS_PROCESS(Register);

  sc_core::sc_in<bool> clk;
  Signals& q;
  std::size_t d;
  std::uint64_t index;
  std::uint64_t edges = 0;

  Register(sc_core::sc_module_name name, Signals& signals, std::uint64_t i, std::uint64_t n)
      : sc_module(name), q(signals), d((i + n - 1) % n), index(i) {
    SC_METHOD(on_edge);
    sensitive << clk.pos();
    dont_initialize();
  }

  void on_edge() {
    q[index].write(q[d].read() * 2654435761ULL + index + 1);
    if (index == 0 && ++edges == g_cycles) sc_core::sc_stop();
  }
};

bool parse(const char* s, std::uint64_t* out) {
  char* end = nullptr;
  *out = std::strtoull(s, &end, 10);
  return *s != '\0' && *end == '\0';
}

}  // namespace

int sc_main(int argc, char* argv[]) {
  std::uint64_t n = 1000;
  if ((argc > 1 && !parse(argv[1], &n)) || (argc > 2 && !parse(argv[2], &g_cycles)) || n == 0) {
    std::fprintf(stderr, "usage: registers [N] [CYCLES]\n");
    return 2;
  }
  // The contract line is the only stdout line: no "stopped by user" note from sc_stop.
  sc_core::sc_report_handler::set_actions("/OSCI/SystemC", sc_core::SC_INFO,
                                          sc_core::SC_DO_NOTHING);
  sc_core::sc_clock clk("clk", 10, sc_core::SC_NS);
  Signals signals("q", n);
  std::vector<Register*> regs;
  for (std::uint64_t i = 0; i < n; ++i) {
    Register* r = new Register(("r" + std::to_string(i)).c_str(), signals, i, n);
    r->clk(clk);
    regs.push_back(r);
  }
  auto t0 = std::chrono::steady_clock::now();
  sc_core::sc_start();
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::uint64_t checksum = 0;
  for (auto& s : signals) checksum += s.read();
  std::printf("end_ns=%llu edges=%llu checksum=%llu\n",
              static_cast<unsigned long long>(sc_core::sc_time_stamp().value() /
                                              sc_core::sc_time(1, sc_core::SC_NS).value()),
              static_cast<unsigned long long>(regs[0]->edges),
              static_cast<unsigned long long>(checksum));
  std::fprintf(stderr, "wall_s=%.4f activations_per_s=%.0f\n", wall,
               static_cast<double>(n) * static_cast<double>(regs[0]->edges) / wall);
  return 0;
}
