#include "seqmatchnet/common/stop_request.h"

#include <csignal>

namespace seqmatchnet {

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
volatile std::sig_atomic_t g_stop_requested = 0;

extern "C" void on_stop_signal(int signal) {
  if (g_stop_requested) {
    // The second request: the user or scheduler insists. Default action, i.e. terminate now.
    std::signal(signal, SIG_DFL);
    std::raise(signal);
    return;
  }
  g_stop_signal = signal;
  g_stop_requested = 1;
}

}  // namespace

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // blocking reads and writes carry on; the loop polls the flag
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
}

bool stop_requested() { return g_stop_requested != 0; }

int stop_signal() { return g_stop_signal; }

void request_stop() { g_stop_requested = 1; }

void clear_stop_request() {
  g_stop_requested = 0;
  g_stop_signal = 0;
}

}  // namespace seqmatchnet
