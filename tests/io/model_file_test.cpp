#include "src/model_io/model_file.hpp"

#include <gtest/gtest.h>

#include <algorithm>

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
    EXPECT_STREQ(e.what(), "m.json: model.f.k = -3: must be in [0, 1e+12] (N/m)");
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

// The fit's covariance beside the model: read when present, every defect named.
TEST(ModelFile, CovarianceIsReadAndCheckedAgainstTheModel) {
  const auto model = parse_model(json::parse(R"({"mass": 0.05, "h": {"form": "constant", "h": 1},
                                                "f": {"form": "linear", "k": 60}})"),
                                 "m");
  auto doc = [](const char* covariance) {
    return json::parse(std::string(R"({"model": {}, "covariance": )") + covariance + "}");
  };
  EXPECT_FALSE(parse_covariance(json::parse(R"({"model": {}})"), model, "m").has_value());
  const auto c = parse_covariance(
      doc(R"({"parameters": ["h.h", "f.k"], "matrix": [[1e-4, -2e-3], [-2e-3, 0.25]],
                               "note": "x"})"),
      model, "m.json");
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->names, (std::vector<std::string>{"h.h", "f.k"}));
  EXPECT_DOUBLE_EQ(c->at(0, 1), -2e-3);
  EXPECT_DOUBLE_EQ(c->at(1, 1), 0.25);
  auto message = [&](const char* covariance) -> std::string {
    try {
      parse_covariance(doc(covariance), model, "m.json");
    } catch (const InputError& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_EQ(message(R"({"parameters": ["h.h1"], "matrix": [[1]]})"),
            "m.json: covariance.parameters = \"h.h1\": not a parameter of this model (\"h.\" or "
            "\"f.\" and a key of its form)");
  EXPECT_EQ(message(R"({"parameters": ["f.k", "f.k"], "matrix": [[1, 0], [0, 1]]})"),
            "m.json: covariance.parameters = \"f.k\": listed twice");
  EXPECT_EQ(message(R"({"parameters": ["h.h", "f.k"], "matrix": [[1, 0]]})"),
            "m.json: covariance.matrix = [[1,0]]: expected 2 rows of 2 numbers, one per parameter");
  EXPECT_EQ(message(R"({"parameters": ["h.h", "f.k"], "matrix": [[1, 0.5], [0.4, 1]]})"),
            "m.json: covariance.matrix[1][0] = 0.4: must equal its mirror [0][1] and be at most "
            "the product of the two sigmas (a covariance)");
  EXPECT_EQ(message(R"({"parameters": ["h.h", "f.k"], "matrix": [[1, 3], [3, 1]]})"),
            "m.json: covariance.matrix[1][0] = 3: must equal its mirror [0][1] and be at most the "
            "product of the two sigmas (a covariance)");
  EXPECT_EQ(message(R"({"parameters": ["h.h"], "matrix": [[-1]]})"),
            "m.json: covariance.matrix[0][0] = -1: a variance must be >= 0");
  EXPECT_EQ(message(R"({"parameters": ["h.h"], "matrix": [["x"]]})"),
            "m.json: covariance.matrix[0][0] = \"x\": expected a finite number");
  EXPECT_EQ(message(R"({"parameters": ["h.h"], "matrix": [[1]], "extra": 2})"),
            "m.json: covariance.extra = 2: unknown key; expected one of: matrix, note, parameters");
}

TEST(ModelFile, FormErrorIsReadAndEachBadEntryNamed) {
  const json good = json::parse(R"({"model": {"mass": 0.05, "h": {"form": "constant", "h": 1},
      "f": {"form": "linear", "k": 10}},
      "form_error": {"note": "x", "depth_relative": 0.2, "t_stop_relative": 0.25, "traces": 3}})");
  const auto e = parse_form_error(good, "m.json");
  ASSERT_TRUE(e);
  EXPECT_EQ(e->depth, 0.2);
  EXPECT_EQ(e->t_stop, 0.25);
  EXPECT_EQ(e->traces, 3u);
  EXPECT_FALSE(parse_form_error(json::parse(R"({"model": {}})"), "m.json"));
  auto bad = [&](const char* key, json value, const char* says) {
    json doc = good;
    doc["form_error"][key] = value;
    try {
      parse_form_error(doc, "m.json");
      ADD_FAILURE() << key << " = " << value.dump() << " accepted";
    } catch (const InputError& err) {
      EXPECT_NE(std::string(err.what()).find(says), std::string::npos) << err.what();
    }
  };
  bad("depth_relative", -0.1, "m.json: form_error.depth_relative = -0.1: expected a relative");
  bad("t_stop_relative", "big", "form_error.t_stop_relative = \"big\": expected a number");
  bad("traces", 2, "form_error.traces = 2: expected the number of left-out traces");
  bad("sigma", 1, "form_error.sigma = 1: unknown key");
}

TEST(ModelFile, EveryViolationIsItsOwnLine) {
  try {
    parse_model(json::parse(R"({"model": {"mass": -1, "g": 1e9, "h": {"form": "constant", "h": -3},
                                          "f": {"form": "linear", "k": "x"}}})"),
                "m.json");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(std::count(what.begin(), what.end(), '\n'), 3) << what;
    for (const char* key : {"m.json: model.mass = -1", "m.json: model.g = 1000000000",
                            "m.json: model.h.h = -3", "m.json: model.f.k = \"x\""})
      EXPECT_NE(what.find(key), std::string::npos) << key << " in " << what;
  }
}

}  // namespace
}  // namespace gi::io
