#include "command_replies.hpp"

namespace archi {

void CommandReplies::reply(std::uint64_t token, std::uint32_t sequence, bool accepted,
                           RejectReason reason, std::string_view text) {
  CommandReply r;
  r.sequence = sequence;
  r.accepted = accepted;
  r.reason = accepted ? RejectReason::none : reason;
  copy_text(r.text, text);
  if (accepted)
    ++accepted_;
  else
    ++rejected_;
  publisher_.status_changed();
  // Every client sees every reply; only the holder with `token` takes it. A plan check's answer
  // goes to the holder that asked for it, even if another has taken the channel meanwhile.
  ReplyRecord record;
  record.token = token;
  record.reply = r;
  area_.replies.publish(record);
}

}  // namespace archi
