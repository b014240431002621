# Test part of tests/dds (liveliness; loopback only, CYCLONEDDS_URI=config/dds/loopback.xml):
# a subscription with a 500 ms liveliness lease and no max_age, so that only the publisher's
# liveliness decides `live_in_alive`; its status elements go out on rt/mcakit_test/live_status.
part: dds_liveliness
loops:
  fast: {period: 2ms}
groups:
  echo:
    loop: fast
    modules:
      features: {type: tactile.Features}
remote:
  domain: 68
  subscribe:
    - {topic: mcakit_test/live_in, to: "echo.features.si[0:8]", name: live_in, qos: {liveliness: 500ms}}
  publish:
    - {topic: mcakit_test/live_status, from: "echo.live_in.so[live_in_age_s, live_in_alive, live_in_received]"}
