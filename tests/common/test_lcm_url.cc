#include <catch2/catch.hpp>

#include "common/cli/lcm_url.h"
#include "common/errors.h"

using cfid::cli::require_local_lcm_url;
using cfid::cli::udpm_ttl;

TEST_CASE("udpm_ttl reads the ttl option as LCM does", "[cli][lcm]") {
  CHECK(udpm_ttl("udpm://239.255.76.67:7667?ttl=0") == 0);
  CHECK(udpm_ttl("udpm://239.255.76.67:7667") == 0);  // LCM's default
  CHECK(udpm_ttl("udpm://239.255.76.67:7667?ttl=1") == 1);
  CHECK(udpm_ttl("udpm://239.255.76.67:7667?recv_buf_size=2097152&ttl=3") == 3);
  CHECK(udpm_ttl("udpm://239.255.76.67:7667?ttl=0&ttl=2") == 2);  // the last one counts
  CHECK(udpm_ttl("udpm://239.255.76.67:7667?recv_buf_size=2097152") == 0);
  CHECK(udpm_ttl("memq://") == -1);
  CHECK(udpm_ttl("file:///tmp/x.lcmlog?mode=r") == -1);
  for (const char* bad : {"udpm://239.255.76.67:7667?ttl=", "udpm://239.255.76.67:7667?ttl=x",
                          "udpm://239.255.76.67:7667?ttl=1x", "udpm://239.255.76.67:7667?ttl=-1",
                          "udpm://239.255.76.67:7667?ttl=256",
                          "udpm://239.255.76.67:7667?ttl=99999999999999999999"}) {
    INFO(bad);
    CHECK_THROWS_AS(udpm_ttl(bad), cfid::InputError);
  }
}

TEST_CASE("a URL that leaves the host is refused unless the network is allowed", "[cli][lcm]") {
  CHECK_NOTHROW(require_local_lcm_url("udpm://239.255.76.67:7667?ttl=0", false));
  CHECK_NOTHROW(require_local_lcm_url("memq://", false));
  CHECK_NOTHROW(require_local_lcm_url("udpm://239.255.76.67:7667?ttl=1", true));
  try {
    require_local_lcm_url("udpm://239.255.76.67:7667?ttl=1", false);
    FAIL("ttl=1 was accepted");
  } catch (const cfid::InputError& e) {
    const std::string what = e.what();
    CHECK(what.find("udpm://239.255.76.67:7667?ttl=1") != std::string::npos);
    CHECK(what.find("--allow-network") != std::string::npos);
  }
}
