// JsonObject: insertion order, escaping, number formats, nesting, file errors.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>

#include "mdsl/stats.hpp"
#include "test_support.hpp"

TEST_CASE("JsonObject keeps order and formats values", "[stats]") {
    mdsl::JsonObject timings;
    timings.add("neighbours", 0.25).add("forces", 1.5);
    mdsl::JsonObject o;
    o.add("scene", "dam \"break\"\n\\ \x01")
        .add("steps", std::uint64_t(18446744073709551615ull))
        .add("offset", std::int64_t(-42))
        .add("particles", 1250)
        .add("dt", 0.1)
        .add("bad", std::numeric_limits<double>::quiet_NaN())
        .add("huge", std::numeric_limits<double>::infinity())
        .add("stable", true)
        .add("timings", timings)
        .add("empty", mdsl::JsonObject());
    o.add("particles", std::size_t(1251));  // replaces in place
    CHECK(o.str() ==
          "{\n"
          "  \"scene\": \"dam \\\"break\\\"\\n\\\\ \\u0001\",\n"
          "  \"steps\": 18446744073709551615,\n"
          "  \"offset\": -42,\n"
          "  \"particles\": 1251,\n"
          "  \"dt\": 0.1,\n"
          "  \"bad\": null,\n"
          "  \"huge\": null,\n"
          "  \"stable\": true,\n"
          "  \"timings\": {\n"
          "    \"neighbours\": 0.25,\n"
          "    \"forces\": 1.5\n"
          "  },\n"
          "  \"empty\": {}\n"
          "}\n");
}

TEST_CASE("JsonObject numbers are short and read back bit-exact", "[stats]") {
    for (const double v : {0.2, 0.1 + 0.2, 1.0 / 3.0, 2.898323335170927e-05, 1e300, 5e-324, -0.0, 62.641839053463301}) {
        mdsl::JsonObject o;
        o.add("v", v);
        const std::string text = o.str();
        const std::size_t at = text.find(": ") + 2;
        const std::string number = text.substr(at, text.find('\n', at) - at);
        CHECK(std::strtod(number.c_str(), nullptr) == v);
        CHECK(number.size() <= 24);
    }
    mdsl::JsonObject o;
    o.add("t_end", 0.2).add("sum", 0.1 + 0.2);
    CHECK(o.str() == "{\n  \"t_end\": 0.2,\n  \"sum\": 0.30000000000000004\n}\n");
}

TEST_CASE("JsonObject writes files and reports failures", "[stats]") {
    mdsl_test::TempDir tmp("json");
    mdsl::JsonObject o;
    o.add("ok", false);
    o.write_file(tmp.str("stats.json"));
    CHECK(mdsl_test::read_text(tmp.str("stats.json")) == "{\n  \"ok\": false\n}\n");
    CHECK_THROWS_AS(o.write_file(tmp.str("missing/dir/stats.json")), std::runtime_error);
    CHECK_THROWS_WITH(o.write_file(tmp.str("missing/dir/stats.json")),
                      Catch::Contains("stats.json") && Catch::Contains("No such file or directory"));
    // A full disk: fopen succeeds, the data fails at fclose; the reason must still reach the message.
    CHECK_THROWS_WITH(o.write_file("/dev/full"),
                      Catch::Contains("cannot write JSON file '/dev/full'") && Catch::Contains("No space left on device"));
}
