// armtrack portal (serve): the HTTPS portal over the recorder's store, the index and the live bus.
#include <sys/stat.h>
#include <armtrack/dds/clock.hpp>
#include <armtrack/live/process.hpp>
#include <armtrack/live/signals.hpp>
#include <armtrack/portal/bus.hpp>
#include <armtrack/portal/crypto.hpp>
#include <armtrack/portal/server.hpp>
#include <armtrack/portal/sync.hpp>
#include <armtrack/portal/tls.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <thread>

#include "commands.hpp"

namespace armtrack::portal_tool {
using namespace armtrack::portal;
namespace fs = std::filesystem;

namespace {

bool has_admin(Index& index) {
  for (const auto& a : index.accounts())
    if (a.role == Role::kAdmin && !a.disabled) return true;
  return false;
}

// First start of the loopback demo: an admin "admin" with a random password in a file only the
// user can read (never printed, so that it lands in no log), and every patient of the store
// assigned to it so that the demo shows something.
void make_first_admin(Index& index, StoreAccess& store, const fs::path& state) {
  const std::string pw = random_token(18);
  index.add_account({0, "admin", Role::kAdmin, hash_password(pw), false, dds::now_ns(), dds::now_ns()});
  const auto file = state / "initial-admin-password";
  {
    std::ofstream o(file, std::ios::trunc);
    o << pw << "\n";
  }
  ::chmod(file.c_str(), 0600);
  const auto id = index.account("admin")->id;
  int n = 0;
  if (store.exists())
    store.read([&](const store::Database& db) {
      for (const auto& s : db.list_sessions()) {
        if (s.meta.playback || index.is_assigned(id, s.meta.patient_id)) continue;
        index.ensure_patient(s.meta.patient_id, dds::now_ns());
        index.assign(id, s.meta.patient_id);
        ++n;
      }
    });
  index.append_audit(
      {dds::now_ns(), "admin", "", "", "account add (admin, first start)", "ok", "command line"});
  std::printf(
      "armtrack portal: first start: made the admin account 'admin' (%d patient(s) of the store assigned "
      "to it); its password is in %s. Sign in with it, then change it on the Account page.\n",
      n, file.c_str());
}

fs::path store_path(const ServeArgs& a) {
  if (!a.db.empty()) {
    if (!fs::exists(a.db)) throw std::runtime_error("there is no session store at " + a.db + " (--db)");
    return a.db;
  }
  const auto p = store::default_db_path();
  if (!fs::exists(p)) store::Database create(p);  // the per-user store is made on first use, as elsewhere
  return p;
}

}  // namespace

int serve(const ServeArgs& a) {
  try {
    live::install_stop_handler();
    const auto state = a.common.state();
    fs::create_directories(state);
    ::chmod(state.c_str(), 0700);
    const bool loopback = is_loopback(a.address);
    auto index = open_index(a.common.index_location());
    if (!loopback && (a.cert.empty() || a.key.empty())) {
      std::fprintf(
          stderr,
          "armtrack portal: refusing to listen on %s without a certificate: give --cert FILE --key FILE "
          "(from the hospital's certificate authority). A self-signed demo certificate is made only for "
          "loopback (127.0.0.1).\n",
          a.address.c_str());
      return 2;
    }
    if (!loopback && !has_admin(*index)) {
      std::fprintf(stderr,
                   "armtrack portal: refusing to listen on %s without an admin account in %s: add one first "
                   "(armtrack portal user add NAME --role admin).\n",
                   a.address.c_str(), index->describe().c_str());
      return 2;
    }
    const fs::path assets = a.assets.empty()
                                ? fs::path(live::self_dir()) / ".." / "share" / "armtrack" / "portal"
                                : fs::path(a.assets);
    if (!fs::exists(assets / "css" / "portal.css")) {
      std::fprintf(
          stderr,
          "armtrack portal: the pages' assets are missing at %s (build the target armtrack_portal_assets, "
          "or give --assets DIR)\n",
          assets.c_str());
      return 2;
    }
    fs::path cert = a.cert, key = a.key;
    if (cert.empty()) {
      cert = state / "demo-cert.pem";
      key = state / "demo-key.pem";
      if (!fs::exists(cert) || !fs::exists(key)) {
        make_self_signed(cert, key);
        std::printf(
            "armtrack portal: made a self-signed certificate for 127.0.0.1 in %s (your browser will warn "
            "once: compare the fingerprint below)\n",
            cert.c_str());
      }
    }
    StoreAccess store(store_path(a), state / "export-cache");
    if (loopback && !has_admin(*index)) make_first_admin(*index, store, state);

    LiveHub hub;
    std::unique_ptr<Bus> bus;
    if (a.live) {
      try {
        bus = std::make_unique<Bus>(hub);
      } catch (const std::exception& e) {
        std::fprintf(stderr,
                     "armtrack portal: cannot join the DDS bus (%s); serving without the live pages\n",
                     e.what());
      }
    }
    SyncOptions so;
    so.smooth = a.smooth;
    so.interval = std::chrono::seconds(std::max(1, static_cast<int>(a.sync_interval)));
    Syncer syncer(*index, store, so);

    AppOptions ao;
    ao.assets = fs::canonical(assets);
    ao.public_origin = a.public_origin;
    ao.live_max_duration = std::chrono::seconds(static_cast<int>(a.live_stream_max));
    App app(*index, store, bus ? &hub : nullptr, ao);
    ServerOptions opts;
    opts.address = a.address;
    opts.port = static_cast<std::uint16_t>(a.port);
    opts.certificate = cert;
    opts.private_key = key;
    opts.workers = a.workers;
    Server server(app, opts);
    if (!a.port_file.empty()) std::ofstream(a.port_file) << server.port() << "\n";
    std::printf(
        "armtrack portal: serving https://%s:%u/ (certificate %s, SHA-256 %s)\n  store %s\n  index %s\n  "
        "live %s\n"
        "Ctrl-C stops.\n",
        a.address == "::1" ? "[::1]" : a.address.c_str(), server.port(), cert.c_str(),
        certificate_fingerprint(cert).c_str(), store.path().c_str(), index->describe().c_str(),
        bus ? "on the DDS bus (CYCLONEDDS_URI), partitions patient.*" : "off");
    std::fflush(stdout);
    server.start();
    while (!live::stop_requested()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    server.stop();
    std::printf("armtrack portal: stopped\n");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack portal: %s\n", e.what());
    return 1;
  }
}

}  // namespace armtrack::portal_tool
