// `odeatlas fields`: the fields a job may record, from the field table.
#pragma once

#include <ostream>

namespace odeatlas {

/// The table as text (name, type, one entry per, needs, units, description), or as the
/// Markdown table of docs/jobs.md.
void print_fields(std::ostream& out, bool markdown);

}  // namespace odeatlas
