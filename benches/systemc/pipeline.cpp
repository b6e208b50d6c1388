// SystemC 2.3 peer of tlm's `pipeline` example (the kernel benchmark contract, docs/kernel-benchmarks.md):
// a source writes tokens 0..TOKENS, one per ns, into a chain of five bounded FIFOs of depth 2;
// stage k reads a token, holds it LAT[k] ns (LAT = 1, 3, 5, 2, 1) and writes token + 1 on; a
// sink reads all TOKENS and stops the simulation.
// stdout: end_ns=<simulated ns at the stop> checksum=<sum of the tokens the sink read>
// stderr: wall_s=<wall time of sc_start only>
// `pipeline TOKENS methods`: the source, stages and sink as SC_METHODs over nb_read/nb_write,
// waiting with next_trigger on the FIFO's events or the hold time (the same output).
#define SC_INCLUDE_DYNAMIC_PROCESSES
#include <systemc>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

const unsigned kLatencyNs[] = {1, 3, 5, 2, 1};
const unsigned kStages = sizeof(kLatencyNs) / sizeof(kLatencyNs[0]);

SC_MODULE(Pipeline) {
  SC_HAS_PROCESS(Pipeline);

  std::vector<sc_core::sc_fifo<std::uint64_t>*> fifos;
  std::uint64_t tokens;
  std::uint64_t checksum = 0;

  // The methods variant's state: the next token to write, whether it was written; per stage
  // whether a token is held and which; the tokens read by the sink.
  std::uint64_t next = 0;
  bool wrote = false;
  bool held[kStages] = {};
  std::uint64_t value[kStages] = {};
  std::uint64_t read_count = 0;

  Pipeline(sc_core::sc_module_name name, std::uint64_t n, bool methods)
      : sc_module(name), tokens(n) {
    for (unsigned k = 0; k <= kStages; ++k) {
      fifos.push_back(new sc_core::sc_fifo<std::uint64_t>(("fifo" + std::to_string(k)).c_str(), 2));
    }
    if (methods) {
      SC_METHOD(source_method);
      for (unsigned k = 0; k < kStages; ++k) {
        sc_core::sc_spawn_options opts;
        opts.spawn_method();
        sc_core::sc_spawn(sc_bind(&Pipeline::stage_method, this, k),
                          ("stage" + std::to_string(k)).c_str(), &opts);
      }
      SC_METHOD(sink_method);
      return;
    }
    SC_THREAD(source);
    for (unsigned k = 0; k < kStages; ++k) {
      sc_core::sc_spawn_options opts;
      sc_core::sc_spawn(sc_bind(&Pipeline::stage, this, k), ("stage" + std::to_string(k)).c_str(),
                        &opts);
    }
    SC_THREAD(sink);
  }

  void source_method() {
    if (wrote) {
      ++next;
      wrote = false;
    }
    if (next == tokens) return;
    if (fifos[0]->nb_write(next)) {
      wrote = true;
      next_trigger(1, sc_core::SC_NS);
    } else {
      next_trigger(fifos[0]->data_read_event());
    }
  }

  void stage_method(unsigned k) {
    for (;;) {
      if (!held[k]) {
        if (fifos[k]->nb_read(value[k])) {
          held[k] = true;
          next_trigger(sc_core::sc_time(kLatencyNs[k], sc_core::SC_NS));
        } else {
          next_trigger(fifos[k]->data_written_event());
        }
        return;
      }
      if (!fifos[k + 1]->nb_write(value[k] + 1)) {
        next_trigger(fifos[k + 1]->data_read_event());
        return;
      }
      held[k] = false;
    }
  }

  void sink_method() {
    std::uint64_t v;
    while (fifos[kStages]->nb_read(v)) {
      checksum += v;
      if (++read_count == tokens) {
        sc_core::sc_stop();
        return;
      }
    }
    next_trigger(fifos[kStages]->data_written_event());
  }

  ~Pipeline() {
    for (auto* f : fifos) delete f;
  }

  void source() {
    for (std::uint64_t i = 0; i < tokens; ++i) {
      fifos[0]->write(i);
      wait(1, sc_core::SC_NS);
    }
  }

  void stage(unsigned k) {
    const sc_core::sc_time hold(kLatencyNs[k], sc_core::SC_NS);
    for (;;) {
      std::uint64_t v = fifos[k]->read();
      wait(hold);
      fifos[k + 1]->write(v + 1);
    }
  }

  void sink() {
    for (std::uint64_t i = 0; i < tokens; ++i) checksum += fifos[kStages]->read();
    sc_core::sc_stop();
  }
};

}  // namespace

int sc_main(int argc, char* argv[]) {
  std::uint64_t tokens = 1000000;
  if (argc > 1) {
    char* end = nullptr;
    tokens = std::strtoull(argv[1], &end, 10);
    if (*argv[1] == '\0' || *end != '\0') {
      std::fprintf(stderr, "usage: pipeline [TOKENS] [threads|methods]\n");
      return 2;
    }
  }
  bool methods = false;
  if (argc > 2) {
    std::string mode = argv[2];
    if (mode != "threads" && mode != "methods") {
      std::fprintf(stderr, "usage: pipeline [TOKENS] [threads|methods]\n");
      return 2;
    }
    methods = mode == "methods";
  }
  // The contract line is the only stdout line: no "stopped by user" note from sc_stop.
  sc_core::sc_report_handler::set_actions("/OSCI/SystemC", sc_core::SC_INFO,
                                          sc_core::SC_DO_NOTHING);
  Pipeline top("top", tokens, methods);
  auto t0 = std::chrono::steady_clock::now();
  sc_core::sc_start();
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("end_ns=%llu checksum=%llu\n",
              static_cast<unsigned long long>(sc_core::sc_time_stamp().value() /
                                              sc_core::sc_time(1, sc_core::SC_NS).value()),
              static_cast<unsigned long long>(top.checksum));
  std::fprintf(stderr, "wall_s=%.4f tokens_per_s=%.0f\n", wall, tokens / wall);
  return 0;
}
