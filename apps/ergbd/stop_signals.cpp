#include "stop_signals.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>

namespace ergbd::cli {
namespace {

std::atomic<bool> g_stop = false;
extern "C" void on_signal(int) {
    if (g_stop.exchange(true)) ::_exit(130);
}

}  // namespace

StopSignals::StopSignals() {
    g_stop = false;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
}

StopSignals::~StopSignals() {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
}

bool StopSignals::requested() {
    return g_stop.load();
}

}  // namespace ergbd::cli
