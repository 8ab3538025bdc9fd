// `odeatlas fields` (see fields_command.hpp).
#include "src/cli/fields_command.hpp"

#include <fmt/format.h>

#include "src/fields/field_table.hpp"

namespace odeatlas {

void print_fields(std::ostream& out, bool markdown) {
  if (markdown) {
    out << field_table_markdown();
    return;
  }
  for (const FieldRow& r : field_rows())
    out << fmt::format("{:<17} {:<8} {:<44} {}\n", r.name, r.type, r.shape, r.needs.empty() ? "-" : r.needs)
        << fmt::format("{:17} {}{}\n", "", r.units.empty() ? "" : "[" + r.units + "] ", r.description);
}

}  // namespace odeatlas
