// Reading back a numeric CSV table a study wrote: comment lines '#', one
// header line of column names, rows of numbers.
#pragma once

#include <cstdlib>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace studies
{
  /// A table of numbers by column name.
  struct CsvTable
  {
    std::vector<std::string>         columns;
    std::vector<std::vector<double>> rows;

    /// The values of `column` (NaN where a row is short); throws
    /// std::runtime_error naming the file when there is no such column.
    std::vector<double> values(const std::string &column) const
    {
      std::size_t c = 0;
      while (c < columns.size() && columns[c] != column)
        ++c;
      if (c == columns.size())
        throw std::runtime_error(file + " has no column '" + column + "'");
      std::vector<double> v;
      for (const auto &row : rows)
        v.push_back(c < row.size() ? row[c] : std::numeric_limits<double>::quiet_NaN());
      return v;
    }

    std::string file;
  };

  /// Read `file`; throws std::runtime_error naming it when it cannot be read
  /// or has no header. A cell that is not a number reads as NaN.
  inline CsvTable read_csv_table(const std::string &file)
  {
    std::ifstream in(file);
    if (!in)
      throw std::runtime_error("cannot read " + file);
    CsvTable    t;
    std::string line;
    t.file      = file;
    auto fields = [](const std::string &s) {
      std::vector<std::string> f(1);
      for (const char ch : s)
        if (ch == ',')
          f.emplace_back();
        else if (ch != '\r')
          f.back() += ch;
      return f;
    };
    while (std::getline(in, line))
      {
        if (line.empty() || line[0] == '#')
          continue;
        if (t.columns.empty())
          {
            t.columns = fields(line);
            continue;
          }
        std::vector<double> row;
        for (const auto &cell : fields(line))
          {
            char        *end = nullptr;
            const double x   = std::strtod(cell.c_str(), &end);
            row.push_back(end != cell.c_str() ? x : std::numeric_limits<double>::quiet_NaN());
          }
        t.rows.push_back(std::move(row));
      }
    if (t.columns.empty())
      throw std::runtime_error(file + " has no header line");
    return t;
  }
} // namespace studies
