// The model type a model file defines, found from its text (src/runtime/model_source.hpp).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "src/runtime/model_source.hpp"
#include "src/util/errors.hpp"

namespace odeatlas {
namespace {

std::string type_of(const std::string& text) { return model_type({text, "m.hpp"}); }

TEST(ModelSource, EveryBuiltInModelHeaderNamesItsType) {
  const std::pair<const char*, const char*> models[] = {{"lorenz", "odeatlas::models::Lorenz"},
                                                        {"bouncing_ball", "odeatlas::models::BouncingBall"},
                                                        {"pressure_relief_valve", "odeatlas::models::PressureReliefValve"},
                                                        {"keller_miksis", "odeatlas::models::KellerMiksis"}};
  for (const auto& [file, type] : models) {
    std::ifstream in(std::string(ODEATLAS_SOURCE_DIR) + "/models/" + file + ".hpp");
    std::ostringstream text;
    text << in.rdbuf();
    EXPECT_EQ(type_of(text.str()), type) << file;
  }
}

TEST(ModelSource, NamespacesOpenAtTheModelAndOnlyThose) {
  EXPECT_EQ(type_of("struct Foo { static constexpr const char* name = \"foo\"; };"), "Foo");
  EXPECT_EQ(type_of("namespace helpers { struct H { int name; }; }\n"
                    "namespace mine {\nnamespace deeper {\nstruct Osc final {\n  static constexpr const char* name = \"osc\";\n"
                    "  void f() { if (true) { } }\n};\n}  // namespace deeper\n}"),
            "mine::deeper::Osc");
  // `name` in a comment, a string or a nested struct does not make a model.
  EXPECT_EQ(type_of("// struct A { static constexpr const char* name = \"a\"; };\n"
                    "struct Outer { struct Inner { static constexpr const char* name = \"x\"; }; };\n"
                    "struct B { const char* s = \"static constexpr const char* name =\"; static constexpr const char* name = \"b\"; };"),
            "B");
}

TEST(ModelSource, NoModelOrTwoAreErrorsNamingTheFile) {
  try {
    type_of("struct A { int x; };");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("m.hpp: no model"), std::string::npos) << e.what();
  }
  try {
    type_of("struct A { static constexpr const char* name = \"a\"; };\n\nstruct B { static constexpr const char* name = \"b\"; };");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("m.hpp:3: a second model (B"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace odeatlas
