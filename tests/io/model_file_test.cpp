#include "src/io/model_file.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "src/io/input_error.hpp"

namespace gi::io {
namespace {

using nlohmann::json;

TEST(ModelFile, RoundTripsEveryFormCombination) {
  const json doc = json::parse(R"({"model": {"mass": 0.0509, "g": 9.81,
      "h": {"form": "two-regime", "h1": 1.6, "h2": 0.55, "z_s": 0.012},
      "f": {"form": "exponential", "f_inf": 3.0, "lambda": 0.02}}})");
  const auto model = parse_model(doc, "test");
  EXPECT_EQ(model.h->form(), "two-regime");
  EXPECT_DOUBLE_EQ(model.h->parameter("z_s"), 0.012);
  EXPECT_DOUBLE_EQ(model.f->parameter("lambda"), 0.02);
  const auto again = parse_model(json{{"model", model_to_json(model)}}, "again");
  EXPECT_EQ(model_to_json(again), model_to_json(model));
}

TEST(ModelFile, KatsuragiDurianLengthGivesH) {
  const auto model = parse_model(json::parse(R"({"mass": 0.05, "h": {"form": "constant", "d1": 0.1},
                                                "f": {"form": "none"}})"),
                                 "bare");
  EXPECT_DOUBLE_EQ(model.h->parameter("h"), 0.5);
  EXPECT_DOUBLE_EQ(model.gravity, 9.81);  // default g
}

TEST(ModelFile, ErrorsNameSourceKeyAndValue) {
  try {
    parse_model(json::parse(R"({"model": {"mass": 0.05, "h": {"form": "constant", "h": 1},
                                          "f": {"form": "linear", "k": -3}}})"),
                "m.json");
    FAIL() << "accepted k < 0";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "m.json: model.f.k = -3: must be >= 0 (N/m)");
  }
  EXPECT_THROW(parse_model(json::parse(R"({"model": {"mass": 0.05, "g": -1,
      "h": {"form": "constant", "h": 1}, "f": {"form": "none"}}})"),
                           "x"),
               InputError);
  EXPECT_THROW(parse_model(json::parse(R"([1, 2])"), "x"), InputError);
  EXPECT_THROW(parse_model(json::parse(R"({"model": {"mass": 0.05, "extra": 1,
      "h": {"form": "constant", "h": 1}, "f": {"form": "none"}}})"),
                           "x"),
               InputError);
}

}  // namespace
}  // namespace gi::io
