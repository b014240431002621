# Test part of tests/dds (bad input; loopback only, CYCLONEDDS_URI=config/dds/loopback.xml):
# what arrives on rt/mcakit_test/bad_in goes into the first 8 tactile cells of
# echo.features.si and is published back from there on rt/mcakit_test/bad_out, every cycle;
# the subscription's counts of rejected samples and foreign publishers on rt/mcakit_test/bad_status.
part: dds_bad_input
loops:
  fast: {period: 2ms}
groups:
  echo:
    loop: fast
    modules:
      features: {type: tactile.Features}
remote:
  domain: 62
  subscribe:
    - {topic: mcakit_test/bad_in, to: "echo.features.si[0:8]", name: bad_in}
  publish:
    - {topic: mcakit_test/bad_out, from: "echo.features.si[0:8]"}
    - {topic: mcakit_test/bad_status, from: "echo.bad_in.so[bad_in_rejected, bad_in_foreign]"}
