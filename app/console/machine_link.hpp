#pragma once
// The console's one connection to the core. Polls its status and telemetry on a timer
// (default 50 Hz), keeps the command channel's heartbeat, notices a lost core within
// kCoreTimeout plus one poll, and sends commands. Everything the console does to the
// machine goes through send().
#include <QObject>
#include <QString>
#include <QTimer>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "archi/protocol/client.hpp"

namespace archi::console {

class MachineLink : public QObject {
  Q_OBJECT
 public:
  explicit MachineLink(QString shm_name, QObject* parent = nullptr);
  ~MachineLink() override;

  /// Starts polling every `interval_ms`; while disconnected it tries to connect every 250 ms.
  void start(int interval_ms = 20);
  /// One poll now: connect if needed, read status and telemetry, check the core is alive.
  void poll();

  bool connected() const { return client_ != nullptr; }
  /// Why the link is down (empty while connected).
  const QString& down_reason() const { return down_reason_; }
  const QString& shm_name() const { return shm_name_; }

  /// The last status read (meaningful while connected).
  const StatusSnapshot& status() const { return status_; }
  /// The newest telemetry sample read, if any since connecting.
  const std::optional<TelemetrySample>& latest() const { return latest_; }
  /// Samples read by the last poll, oldest first.
  std::span<const TelemetrySample> last_batch() const { return {batch_.data(), batch_count_}; }
  /// Samples lost because they were overwritten before being read (since connecting).
  std::uint64_t dropped() const;

  /// Sends a command and returns the core's reply. Without a core, or when the client
  /// fails (channel held by another console, no reply), the reply is a rejection whose
  /// text says why. Emits commandAnswered either way.
  CommandReply send(const Command& command);
  /// Loads a program on the core (begin, segments, commit): the first refusal or the commit's
  /// reply.
  CommandReply send_program(std::span<const Segment> segments);
  /// E-stop: raised through the request flag the core polls, with or without the channel.
  CommandReply estop();

 signals:
  void connectionChanged(bool connected);
  /// After each poll that read telemetry: last_batch() holds the new samples.
  void telemetryArrived();
  void statusChanged();
  void commandAnswered(archi::CommandKind kind, const archi::CommandReply& reply);

 private:
  void go_down(const QString& why);
  static CommandReply refusal(const QString& why);
  /// Runs `call` on the client, turning a missing core or a ProtocolError into a refusal.
  template <class Call>
  CommandReply guarded(CommandKind kind, Call&& call);

  QString shm_name_;
  std::unique_ptr<CoreClient> client_;
  QString down_reason_ = "not connected yet";
  StatusSnapshot status_{};
  std::optional<TelemetrySample> latest_;
  std::vector<TelemetrySample> batch_;
  std::size_t batch_count_ = 0;
  QTimer poll_timer_;
  qint64 next_connect_ms_ = 0;
};

}  // namespace archi::console
