#include "interrupt.hpp"

#include <csignal>

namespace spa::cli {

namespace {
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};

extern "C" void on_signal(int sig) {
  g_signal = sig;
  g_stop = true;
}
}  // namespace

const std::atomic<bool>* install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return &g_stop;
}

int interrupt_signal() { return g_signal; }

}  // namespace spa::cli
