// arkin-arm --can IF --nodes 1-6 [--model default|sluggish|PROFILE.toml] [--profile [NODES=]LIST]...
//           [--log FILE] [--master-id N] [--seconds S] [--lockstep]
// arkin-arm --eds FILE [--profile LIST]     (writes the drive's EDS and exits; no CAN socket)
// A virtual CiA 402 arm on a SocketCAN interface: one drive node per id. A PROFILE.toml gives the joints'
// limits in the robot model's shape (virtual_arm/arm_profile.hpp); --profile gives drives a real drive's
// personality (arm_model.hpp). Prints one status line per second; --log writes every frame received and
// sent as `candump -L` lines. Stops on SIGINT/SIGTERM (or after S s). --lockstep: the drives run on the master's
// simulated time, stepped by its barrier frames (hal/can/lockstep_barrier.hpp; `arkin run --lockstep --can IF`).
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "hal/can/candump_line.hpp"
#include "hal/can/lockstep_barrier.hpp"
#include "hal/can/socketcan_transport.hpp"
#include "hal/canopen/cob_id.hpp"
#include "hal/realtime/realtime_thread.hpp"
#include "hal/virtual_arm/arm_profile.hpp"
#include "hal/virtual_arm/drive_eds.hpp"
#include "hal/virtual_arm/node_list.hpp"
#include "hal/virtual_arm/virtual_arm.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

int usage(const char* why, bool ok = false) {
  std::fprintf(
      ok ? stdout : stderr,
      "arkin-arm: %s\n"
      "usage: arkin-arm --can IF --nodes 1-6 [--model default|sluggish|PROFILE.toml] [--profile [NODES=]LIST]...\n"
      "                 [--log FILE] [--master-id 127] [--seconds S] [--lockstep]\n"
      "       arkin-arm --eds FILE [--nodes ...] [--profile LIST]   write the (first) drive's EDS and exit\n"
      "--profile: comma-separated personalities for every node, or for NODES only (as --nodes: 4-6=...);\n"
      "           repeatable. Known: %s\n"
      "--lockstep: run on the master's simulated time (`arkin run --lockstep --can IF`), stepped by its barriers\n",
      why, arkin::hal::known_profiles());
  return ok ? 0 : 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string iface, nodes_text = "1-6", model_name = "default", log_path, eds_path;
  std::vector<std::string> profiles;
  int master_id = 0x7F;
  double seconds = 0.0;
  bool lockstep = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (a == "--help" || a == "-h") return usage("a virtual CiA 402 arm on SocketCAN", true);
    if (a == "--lockstep") {
      lockstep = true;
      continue;
    }
    if (a != "--can" && a != "--nodes" && a != "--model" && a != "--log" && a != "--master-id" && a != "--seconds" &&
        a != "--profile" && a != "--eds") {
      return usage(("unknown option " + a).c_str());
    }
    if (!(v = value())) return usage((a + " needs a value").c_str());
    if (a == "--can") iface = v;
    if (a == "--nodes") nodes_text = v;
    if (a == "--model") model_name = v;
    if (a == "--log") log_path = v;
    if (a == "--master-id") master_id = std::atoi(v);
    if (a == "--seconds") seconds = std::atof(v);
    if (a == "--profile") profiles.emplace_back(v);
    if (a == "--eds") eds_path = v;
  }
  if (iface.empty() && eds_path.empty()) return usage("--can IF (or --eds FILE) is required");
  std::vector<int> ids;
  if (std::string e = arkin::hal::parse_node_list(nodes_text, arkin::hal::limits::kMaxNodes, ids); !e.empty()) {
    return usage(e.c_str());
  }
  arkin::hal::ArmModel model;
  const bool profile = model_name.size() > 5 && model_name.compare(model_name.size() - 5, 5, ".toml") == 0;
  if (profile) {
    if (std::string e = arkin::hal::load_arm_profile(model_name, ids.front(), ids.size(), model); !e.empty()) {
      std::fprintf(stderr, "arkin-arm: --model %s\n%s", model_name.c_str(), e.c_str());
      return 2;
    }
  } else if (std::string e = arkin::hal::arm_model_by_name(model_name, ids.front(), ids.size(), model); !e.empty()) {
    return usage(e.c_str());
  }
  for (std::size_t j = 0; j < ids.size(); ++j) model.node_ids[j] = ids[j];
  for (const std::string& spec : profiles) {
    if (std::string e = arkin::hal::apply_profiles(spec, model); !e.empty()) return usage(e.c_str());
  }
  if (!eds_path.empty()) {
    const std::size_t slash = eds_path.find_last_of('/');
    const std::string text = arkin::hal::write_drive_eds(
        model.drives[0], model, slash == std::string::npos ? eds_path : eds_path.substr(slash + 1));
    FILE* eds = std::fopen(eds_path.c_str(), "w");
    if (!eds || std::fwrite(text.data(), 1, text.size(), eds) != text.size() || std::fclose(eds) != 0) {
      std::fprintf(stderr, "arkin-arm: --eds %s: %s\n", eds_path.c_str(), std::strerror(errno));
      return 1;
    }
    std::printf("arkin-arm: wrote %s (%zu bytes, personality %s)\n", eds_path.c_str(), text.size(),
                arkin::hal::personality_names(model.drives[0].personality).c_str());
    return 0;
  }

  FILE* log = nullptr;
  if (!log_path.empty() && !(log = std::fopen(log_path.c_str(), "w"))) {
    std::fprintf(stderr, "arkin-arm: --log %s: %s\n", log_path.c_str(), std::strerror(errno));
    return 1;
  }

  arkin::hal::SocketCanOptions options;
  options.interface_name = iface;
  options.receive_buffer_bytes = 4 << 20;  // a stalled arm must not lose frames
  std::string error;
  // Exactly what the drives listen to (VirtualArm::filters lists the same set).
  for (std::size_t j = 0; j < ids.size(); ++j) {
    (void)options.filters.push_back({arkin::hal::canopen::rpdo1_id(ids[j]), 0x7FF});
    (void)options.filters.push_back({arkin::hal::canopen::sdo_rx_id(ids[j]), 0x7FF});
  }
  (void)options.filters.push_back({arkin::hal::canopen::kNmt, 0x7FF});
  (void)options.filters.push_back({arkin::hal::canopen::kSync, 0x7FF});
  (void)options.filters.push_back({arkin::hal::canopen::heartbeat_id(master_id), 0x7FF});
  if (lockstep)
    (void)options.filters.push_back({arkin::hal::kLockstepBarrierId | arkin::hal::kFilterExtendedFlag, 0x1FFFFFFF});
  auto bus = arkin::hal::SocketCanTransport::open(options, error);
  if (!bus) {
    std::fprintf(stderr, "arkin-arm: %s\n", error.c_str());
    return 1;
  }
  arkin::hal::LockstepArmPort lockstep_port(*bus);
  std::optional<arkin::hal::VirtualArm> arm_storage;
  // A new arm: at start, and in lockstep at each master's probe (a new run on simulated time starts from power-on).
  const auto power_on = [&] {
    arm_storage.emplace(model, lockstep ? static_cast<arkin::hal::CanTransport&>(lockstep_port) : *bus);
    if (log) {
      arm_storage->set_frame_observer([&](const arkin::hal::CanFrame& f, bool sent) {
        char line[arkin::hal::kCandumpLineMax];
        const std::int64_t t = sent || f.timestamp_ns == 0 ? arkin::hal::realtime_now_ns() : f.timestamp_ns;
        const std::size_t n = arkin::hal::format_candump_line(f, t, iface, line, sizeof(line));
        std::fwrite(line, 1, n, log);
      });
    }
  };
  power_on();
  arkin::hal::VirtualArm* arm = &*arm_storage;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const arkin::hal::RealtimeResult rt = arkin::hal::make_thread_realtime({80, -1, true});
  std::string personalities;
  for (const std::string& spec : profiles) personalities += " --profile " + spec;
  std::printf("arkin-arm: %zu nodes on %s (model %s%s%s); %s\n", ids.size(), iface.c_str(), model_name.c_str(),
              personalities.c_str(), lockstep ? ", lockstep" : "", rt.message.c_str());
  std::fflush(stdout);

  const std::int64_t start = arkin::hal::monotonic_now_ns();
  std::int64_t next_status = start + 1'000'000'000;
  while (!g_stop) {
    bus->wait_readable(1'000'000);
    const std::int64_t now = arkin::hal::monotonic_now_ns();
    if (lockstep) {
      // The drives' time is the master's: one step per barrier, with the frames sent before it (bounded per pass).
      std::int64_t t = 0;
      for (int k = 0; k < 64 && lockstep_port.next_barrier(t); ++k) {
        if (t >= 0) {
          arm->step(t);
        } else {
          power_on();
          arm = &*arm_storage;
        }
        (void)lockstep_port.echo(t);
      }
    } else {
      arm->step(now);
    }
    if (now >= next_status) {
      char line[2048];
      arm->format_status(line, sizeof(line));
      std::printf("%s\n", line);
      std::fflush(stdout);
      if (log) std::fflush(log);
      next_status += 1'000'000'000;
    }
    if (seconds > 0.0 && static_cast<double>(now - start) * 1e-9 >= seconds) break;
  }
  char line[2048];
  arm->format_status(line, sizeof(line));
  std::printf("%s\narkin-arm: stopped\n", line);
  if (log) std::fclose(log);
  return 0;
}
