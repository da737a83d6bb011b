/* ----------------------------------------------------------------------
   granwave: a C entry point for granwave.core.dumps (ctypes): the rows of
   a text dump's snapshot parsed at once, each number as Python's float()
   parses it (strtod: correctly rounded), in the C locale whatever the
   process's
------------------------------------------------------------------------- */

#include <cstdlib>
#include <locale.h>

namespace {

const locale_t c_locale = newlocale(LC_NUMERIC_MASK, "C", static_cast<locale_t>(nullptr));

bool blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

}    // namespace

/* ----------------------------------------------------------------------
   rows lines of width numbers each, from the NUL-terminated text, into
   out (row-major); returns how many rows were whole: a row that ends early,
   has more numbers or holds something else stops the parse there
------------------------------------------------------------------------- */

extern "C" long gw_parse_rows(const char *text, long rows, long width, double *out)
{
  const char *at = text;
  for (long r = 0; r < rows; ++r) {
    for (long c = 0; c < width; ++c) {
      while (blank(*at)) ++at;
      if (*at == '\n' || *at == '\0') return r;    // strtod would read on into the next row
      char *end = nullptr;
      out[r * width + c] = strtod_l(at, &end, c_locale);
      if (end == at) return r;
      at = end;
    }
    while (blank(*at)) ++at;
    if (*at == '\n') ++at;
    else if (*at != '\0' || r + 1 < rows) return r;
  }
  return rows;
}
