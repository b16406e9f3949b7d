// liftgym: the command-line entry point. `liftgym serve` runs the env server; `liftgym list`
// prints the registered env ids.

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "liftgym/env/registry.h"
#include "liftgym/server/run_until_signal.h"
#include "liftgym/server/server.h"

namespace {

void PrintEnvs(std::FILE* out) {
  for (const auto* reg : liftgym::Registry::Builtin().List()) {
    std::fprintf(out, "  %-24s %s\n", reg->env_id.c_str(), reg->description.c_str());
  }
}

void Usage(std::FILE* out) {
  std::fprintf(out,
               "liftgym %s: Bullet-simulated robot lifting cells behind a Gym-style API\n"
               "(liftgym.v1 Protobuf messages over ZeroMQ).\n\n"
               "usage:\n"
               "  liftgym serve [options]   run the env server until SIGINT or SIGTERM\n"
               "  liftgym list              print the env ids this server can make\n"
               "  liftgym keygen            print a new CurveZMQ key pair (Z85)\n"
               "  liftgym --help | --version\n\n"
               "serve options:\n"
               "  --bind ENDPOINT           ZeroMQ endpoint to bind (default tcp://127.0.0.1:5555);\n"
               "                            tcp://127.0.0.1:* picks a free port, ipc:///tmp/x.sock\n"
               "                            a Unix socket. Loopback only unless --allow-remote.\n"
               "  --allow-remote            permit a tcp bind to a non-loopback address (the\n"
               "                            protocol has no authentication: trusted networks only)\n"
               "  --threads N               worker threads stepping envs (default: one per core)\n"
               "  --idle-timeout SECONDS    close a client's envs after this long without a\n"
               "                            request (default 600)\n"
               "  --max-message-bytes N     largest request accepted (default 67108864)\n"
               "  --max-envs N              envs one client may hold at once (default 256)\n"
               "  --curve-secret FILE       CurveZMQ: encrypt, with this server secret key ...\n"
               "  --curve-allow FILE        ... and admit only the client public keys listed here\n"
               "                            (one per line); a remote bind is then permitted\n\n"
               "The server prints 'listening on ENDPOINT' on stdout once bound.\n\n"
               "envs:\n",
               LIFTGYM_VERSION);
  PrintEnvs(out);
}

bool ParseNumber(const char* flag, const char* text, double min, double* out) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (!end || *end != '\0' || !(v >= min)) {
    std::fprintf(stderr, "liftgym: %s expects a number >= %g, got '%s'\n", flag, min, text);
    return false;
  }
  *out = v;
  return true;
}

int Serve(int argc, char** argv) {
  liftgym::server::ServerOptions options;
  std::string curve_secret, curve_allow;
  for (int i = 2; i < argc; ++i) {
    const std::string_view arg = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "liftgym: %s needs a value\n", argv[i]);
        std::exit(2);
      }
      return argv[++i];
    };
    double number = 0;
    if (arg == "--bind") {
      options.bind = value();
    } else if (arg == "--allow-remote") {
      options.allow_remote = true;
    } else if (arg == "--threads") {
      if (!ParseNumber("--threads", value(), 0, &number)) return 2;
      options.worker_threads = static_cast<std::size_t>(number);
    } else if (arg == "--idle-timeout") {
      if (!ParseNumber("--idle-timeout", value(), 0.001, &number)) return 2;
      options.idle_timeout = std::chrono::milliseconds(static_cast<long long>(number * 1000));
    } else if (arg == "--max-message-bytes") {
      if (!ParseNumber("--max-message-bytes", value(), 64, &number)) return 2;
      options.service.max_message_bytes = static_cast<std::int64_t>(number);
    } else if (arg == "--max-envs") {
      if (!ParseNumber("--max-envs", value(), 1, &number)) return 2;
      options.service.max_envs_per_session = static_cast<std::size_t>(number);
    } else if (arg == "--curve-secret") {
      curve_secret = value();
    } else if (arg == "--curve-allow") {
      curve_allow = value();
    } else if (arg == "--help" || arg == "-h") {
      Usage(stdout);
      return 0;
    } else {
      std::fprintf(stderr, "liftgym: unknown serve option '%s' (see liftgym --help)\n", argv[i]);
      return 2;
    }
  }
  if (curve_secret.empty() != curve_allow.empty()) {
    std::fprintf(stderr, "liftgym: --curve-secret and --curve-allow go together\n");
    return 2;
  }
  try {
    liftgym::server::ApplyCurveFlags(curve_secret, curve_allow, options);
    liftgym::server::Server server(options);
    liftgym::server::RunUntilSignal(server);
  } catch (const liftgym::Error& e) {
    std::fprintf(stderr, "liftgym: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    Usage(stderr);
    return 2;
  }
  const std::string_view command = argv[1];
  if (command == "--help" || command == "-h" || command == "help") {
    Usage(stdout);
    return 0;
  }
  if (command == "--version") {
    std::printf("liftgym %s, protocol liftgym.v1\n", LIFTGYM_VERSION);
    return 0;
  }
  if (command == "list") {
    PrintEnvs(stdout);
    return 0;
  }
  if (command == "serve") return Serve(argc, argv);
  if (command == "keygen") {
    try {
      const auto keys = liftgym::server::GenerateCurveKeyPair();
      std::printf("public %s\nsecret %s\n", keys.public_key.c_str(), keys.secret_key.c_str());
      return 0;
    } catch (const liftgym::Error& e) {
      std::fprintf(stderr, "liftgym: %s\n", e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "liftgym: unknown command '%s' (see liftgym --help)\n", argv[1]);
  return 2;
}
