// edgefly-msg-echo: test tool. For every message type, takes rt/<ns>/test/<type>/ping and writes the
// same sample back on rt/<ns>/test/<type>/pong. Used by the round-trip tests.
#include "message_types.hpp"

#include "edgefly/common/app.hpp"

#include <memory>
#include <vector>

namespace {
struct Echo {
  virtual ~Echo() = default;
};
template <class Msg, class PubSub>
struct TypedEcho : Echo {
  TypedEcho(edgefly::app::Context& ctx, const std::string& slug)
      : writer(ctx.participant(), ctx.topic("test/" + slug + "/pong"), edgefly::dds::Qos::stream(10)),
        reader(ctx.participant(), ctx.topic("test/" + slug + "/ping"), edgefly::dds::Qos::stream(10),
               [this](const Msg& m, const edgefly::dds::SampleMeta&) { writer.write(m); }) {}
  edgefly::dds::Writer<Msg, PubSub> writer;
  edgefly::dds::Reader<Msg, PubSub> reader;
};
}  // namespace

int main(int argc, char** argv) {
  return edgefly::app::run(
      argc, argv, {"edgefly-msg-echo", "Echoes every edgefly message type back (test tool)", "msg_echo"}, nullptr,
      [](edgefly::app::Context& ctx) {
        std::vector<std::unique_ptr<Echo>> echoes;
#define EDGEFLY_ECHO(Msg, PubSub, Name) \
  echoes.push_back(std::make_unique<TypedEcho<Msg, PubSub>>(ctx, edgefly::test::type_slug(#Msg)));
        EDGEFLY_MESSAGE_TYPES(EDGEFLY_ECHO)
#undef EDGEFLY_ECHO
        ctx.log().info("echoing {} message types", echoes.size());
        ctx.wait_for_shutdown();
      });
}
