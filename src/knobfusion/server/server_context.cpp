#include "knobfusion/server/server_context.hpp"

#include "knobfusion/server/log.hpp"

namespace kf::server {

bool ServerContext::token_ok(const std::string& presented) const {
  const std::string& expected = options.token;
  if (expected.empty()) return true;
  unsigned char diff = presented.size() == expected.size() ? 0 : 1;
  for (std::size_t i = 0; i < presented.size(); ++i)
    diff |= static_cast<unsigned char>(presented[i] ^ expected[i % expected.size()]);
  return diff == 0;
}

void ServerContext::client_dropped(const std::string& peer, const std::string& reason) {
  ++dropped_;
  log_event("{}: dropped: {}", peer, reason);
  const std::lock_guard<std::mutex> lock(mutex_);
  recent_drops_.push_back(peer + ": " + reason);
  if (recent_drops_.size() > 50) recent_drops_.pop_front();
}

nlohmann::json ServerContext::stats() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return {
      {"connections_accepted", accepted_.load()},
      {"clients_dropped", dropped_.load()},
      {"results_dropped_unread", results_dropped_.load()},
      {"recent_drop_reasons", std::vector<std::string>(recent_drops_.begin(), recent_drops_.end())},
      {"viewers", hub.stats()}};
}

}  // namespace kf::server
