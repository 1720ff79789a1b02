#pragma once
// The console's connection to the core, in two parts so that the GUI thread never waits:
//
// - a reader (GUI thread) polls status and telemetry on a timer (default 50 Hz) and notices
//   a lost core within kCoreTimeout plus one poll. It never sends a command.
// - a command thread owns the only CoreClient that sends: it executes the queued requests
//   in order (send, send_program), keeps the channel's heartbeat while the GUI is alive, and
//   delivers each reply back on the GUI thread (the handler given with the request, then
//   commandAnswered).
//
// E-stop does not queue behind anything: estop() raises the request flag the core polls
// every tick (CoreClient::request_estop(), no channel needed) at once from the GUI thread,
// drops every request not yet sent, and then queues an estop command.
#include <QObject>
#include <QPointer>
#include <QString>
#include <QTimer>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <thread>
#include <vector>

#include "archi/protocol/client.hpp"
#include "archi/protocol/program_feed.hpp"

namespace archi::console {

class MachineLink : public QObject {
  Q_OBJECT
 public:
  /// Called on the GUI thread with the core's reply (or a refusal saying why none came).
  using ReplyHandler = std::function<void(const CommandReply&)>;

  explicit MachineLink(QString shm_name, QObject* parent = nullptr);
  ~MachineLink() override;  ///< stops the command thread (its client releases the channel)

  /// Starts polling every `interval_ms`; while disconnected it tries to connect every 250 ms.
  void start(int interval_ms = 20);
  /// One poll now: connect if needed, read status and telemetry, check the core is alive.
  void poll();

  bool connected() const { return reader_ != nullptr; }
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

  /// Queues a command; returns at once. `on_reply` (and commandAnswered) get the core's
  /// reply, or a refusal whose text says why (no core, channel held by another console, no
  /// reply, dropped by an e-stop). A jog queued behind a jog not yet sent replaces it.
  /// `on_reply` runs only while `context` still exists.
  void send(const Command& command, QObject* context = nullptr, ReplyHandler on_reply = {});
  /// Queues a program load (begin, segments, commit): the reply is the first refusal or the
  /// commit's. A program longer than the core's queue streams (protocol/program_feed.hpp):
  /// the command thread sends its next part whenever the core has room, and a refusal of one
  /// comes through commandAnswered(program_commit, …). An e-stop abandons it.
  void send_program(std::vector<Segment> segments, QObject* context = nullptr,
                    ReplyHandler on_reply = {});
  /// The same for the segments `source` makes, called on the command thread (a program planned
  /// in windows while it runs: planned_segments.hpp); a null source is refused.
  void send_program(std::function<std::unique_ptr<SegmentSource>()> source,
                    QObject* context = nullptr, ReplyHandler on_reply = {});
  /// E-stop, whatever the command thread is doing: see the top of this file.
  void estop();
  /// E-stops since construction (a reply handler can tell whether one came in between).
  std::uint64_t estops() const { return estops_; }
  /// Requests queued or being executed.
  bool busy() const { return pending_.load(std::memory_order_acquire) > 0; }

 signals:
  void connectionChanged(bool connected);
  /// After each poll that read telemetry: last_batch() holds the new samples.
  void telemetryArrived();
  void statusChanged();
  void commandAnswered(archi::CommandKind kind, const archi::CommandReply& reply);

 private:
  struct Request {
    CommandKind kind = CommandKind::ping;
    Command command;
    /// For program_commit: what makes its segments (held_segments.hpp for a whole load).
    std::function<std::unique_ptr<SegmentSource>()> source;
    ReplyHandler on_reply;
    QPointer<QObject> context;
    bool has_context = false;
    std::uint64_t estop_generation = 0;
  };
  /// A program load's request, its segments not yet in it.
  static Request program_load(QObject* context, ReplyHandler on_reply);
  void go_down(const QString& why);
  /// Command thread: nothing more of the program is sent.
  void end_feed();
  /// Reads every telemetry sample published since the last read into batch_.
  void read_batch();
  static CommandReply refusal(const QString& why);
  void enqueue(Request r);
  void deliver(const Request& r, const CommandReply& reply);
  /// The command thread: executes requests, keeps the heartbeat.
  void command_loop();
  CommandReply execute(std::unique_ptr<CoreClient>& client, Request& r);
  /// Command thread: the streamed program's next part, if the core has room for it.
  void top_up(CoreClient& client);

  QString shm_name_;
  std::unique_ptr<CoreClient> reader_;
  QString down_reason_ = "not connected yet";
  StatusSnapshot status_{};
  std::optional<TelemetrySample> latest_;
  std::vector<TelemetrySample> batch_;
  std::size_t batch_count_ = 0;
  QTimer poll_timer_;
  qint64 next_connect_ms_ = 0;
  std::uint64_t estops_ = 0;

  // Shared with the command thread.
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Request> queue_;
  bool quit_ = false;
  std::atomic<int> pending_{0};

  // Command thread only: the program being streamed, and the e-stop generation it began in.
  std::unique_ptr<SegmentSource> source_;  ///< what gives its segments
  std::unique_ptr<ProgramFeed> feed_;
  std::uint64_t feed_generation_ = 0;
  std::atomic<std::uint64_t> estop_generation_{0};
  /// CLOCK_MONOTONIC of the GUI's last poll: the channel's heartbeat stops when the GUI
  /// freezes, so that the core's watchdog still sees a console that cannot react.
  std::atomic<std::int64_t> gui_alive_ns_{0};
  std::thread thread_;
};

}  // namespace archi::console
