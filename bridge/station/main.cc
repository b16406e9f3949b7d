// liftgym_bridge: the liftgym.v1 endpoint of a real tactile cell. It serves TactileCell-v0 and
// TactileProbe-v0 with the simulator's spaces, but on the devices named in the cell config (UR10
// over RTDE, Robotiq 3-Finger over Modbus TCP, OptoForce DAQs over UDP), through the safety layer
// of bridge/cell. An agent moves from the simulator to the robot by changing its endpoint.
//
//   liftgym_bridge --config cell.json [--bind tcp://127.0.0.1:5556]
//                  [--curve-secret FILE --curve-allow FILE]
//
// The operator's console is stdin: one command per line, answered on stdout.

#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>

#include "liftgym/bridge/cell/hardware_cell.h"
#include "liftgym/bridge/station/hardware_station.h"
#include "liftgym/server/run_until_signal.h"
#include "liftgym/server/server.h"

namespace {

using liftgym::bridge::cell::HardwareCell;
using liftgym::bridge::station::OperatorDesk;

// Set by SIGINT or SIGTERM (RunUntilSignal): the console stops reading.
std::atomic<bool> g_stop{false};

void Usage(FILE* out) {
  std::fprintf(out,
               "usage: liftgym_bridge --config CELL.json [--bind ENDPOINT] [--threads N]\n"
               "                      [--curve-secret FILE --curve-allow FILE]\n"
               "Serves the tactile cell's env ids (TactileCell-v0, TactileProbe-v0) on the real devices.\n"
               "  --config FILE        devices, calibration and safety limits (bridge/cell/tactile_cell.example.json)\n"
               "  --bind ENDPOINT      default tcp://127.0.0.1:5556; loopback only unless CurveZMQ is on\n"
               "  --curve-secret FILE  this bridge's CurveZMQ secret key (liftgym keygen) ...\n"
               "  --curve-allow FILE   ... and the public keys of the clients allowed in, one per line\n"
               "Operator console (stdin), one command per line:\n"
               "  ready [NAME]     the object is placed as the bridge asked (NAME goes in the log)\n"
               "  recover NAME     clear a safety fault after the cause is dealt with (logged)\n"
               "  status           the cell's state and what the bridge waits for\n"
               "  hold             stop the arm now\n");
}

std::string StatusLine(HardwareCell& cell, OperatorDesk& desk) {
  const auto s = cell.status();
  std::ostringstream out;
  out << "connected " << (s.connected ? "yes" : "no") << ", servoing " << (s.servoing ? "yes" : "no")
      << ", fault " << (s.fault ? s.fault->message : "none") << ", watchdog trips " << s.watchdog_trips
      << ", waiting for " << desk.pending().value_or("nothing");
  return out.str();
}

// The console: poll stdin so that shutdown does not wait for a line.
void Console(HardwareCell& cell, OperatorDesk& desk) {
  std::string buffer;
  while (!g_stop) {
    pollfd fd{STDIN_FILENO, POLLIN, 0};
    if (::poll(&fd, 1, 200) <= 0) continue;
    char chunk[256];
    const ssize_t n = ::read(STDIN_FILENO, chunk, sizeof chunk);
    if (n <= 0) return;  // stdin closed: no operator console
    buffer.append(chunk, static_cast<std::size_t>(n));
    for (auto nl = buffer.find('\n'); nl != std::string::npos; nl = buffer.find('\n')) {
      std::istringstream line(buffer.substr(0, nl));
      buffer.erase(0, nl + 1);
      std::string command, name;
      line >> command >> name;
      try {
        if (command == "ready") {
          std::puts(desk.Confirm(name.empty() ? "console" : name) ? "ok" : "error: nothing to confirm");
        } else if (command == "recover") {
          if (name.empty()) throw liftgym::Error(liftgym::ErrorCode::kInvalidArgument, "recover needs the operator's name");
          cell.Recover(name);
          std::puts("ok");
        } else if (command == "status") {
          std::printf("%s\n", StatusLine(cell, desk).c_str());
        } else if (command == "hold") {
          cell.Hold("operator console");
          std::puts("ok");
        } else if (!command.empty()) {
          std::printf("error: unknown command '%s' (ready, recover, status, hold)\n", command.c_str());
        }
      } catch (const std::exception& e) {
        std::printf("error: %s\n", e.what());
      }
      std::fflush(stdout);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path, curve_secret, curve_allow;
  liftgym::server::ServerOptions options;
  options.bind = "tcp://127.0.0.1:5556";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "liftgym_bridge: %s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--config") {
      config_path = value();
    } else if (arg == "--bind") {
      options.bind = value();
    } else if (arg == "--threads") {
      const std::string text = value();
      char* end = nullptr;
      const unsigned long n = std::strtoul(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || text[0] == '-' || n > 256) {
        std::fprintf(stderr, "liftgym_bridge: --threads wants an integer in 0..256, got '%s'\n", text.c_str());
        return 2;
      }
      options.worker_threads = static_cast<std::size_t>(n);
    } else if (arg == "--curve-secret") {
      curve_secret = value();
    } else if (arg == "--curve-allow") {
      curve_allow = value();
    } else if (arg == "--help" || arg == "-h") {
      Usage(stdout);
      return 0;
    } else {
      std::fprintf(stderr, "liftgym_bridge: unknown option '%s' (see --help)\n", arg.c_str());
      return 2;
    }
  }
  if (config_path.empty() || curve_secret.empty() != curve_allow.empty()) {
    Usage(stderr);
    return 2;
  }
  try {
    HardwareCell cell(liftgym::bridge::cell::LoadCellConfig(config_path));
    OperatorDesk desk([](const std::string& request) {
      std::printf("operator: %s (type 'ready NAME' when done)\n", request.c_str());
      std::fflush(stdout);
    });
    cell.Connect();
    std::printf("connected to the cell\n");
    liftgym::Registry registry;
    liftgym::bridge::station::RegisterHardwareTactileEnvs(registry, cell, desk);
    options.remote_requires_curve = true;
    liftgym::server::ApplyCurveFlags(curve_secret, curve_allow, options);
    options.service.registry = &registry;
    options.service.backend = "hardware";
    options.service.max_envs_per_session = 1;
    liftgym::server::Server server(options);
    std::thread console([&] { Console(cell, desk); });
    try {
      liftgym::server::RunUntilSignal(server, &g_stop);
    } catch (...) {
      g_stop = true;
      console.join();
      throw;
    }
    g_stop = true;
    console.join();
    cell.Disconnect();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "liftgym_bridge: %s\n", e.what());
    return 1;
  }
  return 0;
}
