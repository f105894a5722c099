#include <studies/brazilian/brazilian_study.h>
#include <studies/compression/compression_study.h>
#include <studies/coupled_column/coupled_column_study.h>
#include <studies/coupled_wave_bar/coupled_wave_bar_study.h>
#include <studies/cyclic/cyclic_study.h>
#include <studies/dam/dam_study.h>
#include <studies/direct_shear/direct_shear_study.h>
#include <studies/far_field/far_field_study.h>
#include <studies/generic/generic_study.h>
#include <studies/slope_sliding/slope_sliding_study.h>
#include <studies/study_registry.h>
#include <studies/tunnel/trapdoor_study.h>
#include <studies/tunnel/tunnel_study.h>

#include <algorithm>
#include <iomanip>
#include <sstream>

namespace studies
{
  const std::vector<StudyEntry> &study_registry()
  {
    using namespace far_field;
    // name, summary, output section, needs materials, declare, run in 2D, run in 3D
    static const std::vector<StudyEntry> registry = {
        {"generic", "particles and walls from the deck, run in stages", "run", true, declare_generic_study,
         run_generic_study<2>, run_generic_study<3>},
        {"direct shear", "the PFC textbook's shear box test", "direct shear", true,
         declare_direct_shear_study, run_direct_shear_study<2>, run_direct_shear_study<3>},
        {"biaxial", "compression of a specimen under a confining pressure, rigid walls or a membrane",
         "biaxial", true, declare_compression_study, run_compression_study<2>, nullptr},
        {"triaxial", "compression of a cylindrical or cubical specimen under a confining pressure",
         "triaxial", true, declare_compression_study, nullptr, run_compression_study<3>},
        {"cyclic",
         "a biaxial or triaxial specimen cycled at strain amplitudes (modulus reduction, damping) or at "
         "constant volume to liquefaction",
         "cyclic loading", true, declare_cyclic_study, run_cyclic_study<2>, run_cyclic_study<3>},
        {"brazilian", "the splitting test of a bonded disc (2D) or cylinder (3D)", "brazilian", true,
         declare_brazilian_study, run_brazilian_study<2>, run_brazilian_study<3>},
        {"uniaxial compression", "unconfined compression of a bonded rectangle (2D) or cylinder (3D)",
         "uniaxial compression", true, declare_brazilian_study, run_brazilian_study<2>,
         run_brazilian_study<3>},
        {"tunnel", "all-FE: a circular opening under in-situ stress", "tunnel", false,
         declare_far_field_study<declare_tunnel>, run_far_field_study<run_tunnel>, nullptr},
        {"shallow tunnel", "all-FE: staged excavation under a ground surface, the settlement trough",
         "shallow tunnel", false, declare_far_field_study<declare_shallow_tunnel>,
         run_far_field_study<run_shallow_tunnel>, nullptr},
        {"slope sliding",
         "a slope of discs: built by deposit and cut, its factor of safety by strength reduction",
         "slope sliding", true, declare_slope_sliding_study, run_slope_sliding_study_2d, nullptr},
        {"dam", "a rockfill dam of discs: built in lifts, shaken at its base by a scaled record", "dam", true,
         declare_dam_study, run_dam_study_2d, nullptr},
        {"tunnel excavation",
         "a tunnel dug out of a ground of discs, its support released in stages: trough, ground loss, "
         "arching",
         "tunnel excavation", true, declare_tunnel_excavation_study, run_tunnel_excavation_study_2d, nullptr},
        {"trapdoor",
         "arching over a strip of the base lowered under a layer of discs, beside Terzaghi's formula",
         "trapdoor", true, declare_trapdoor_study, run_trapdoor_study_2d, nullptr},
        {"slope", "all-FE: the factor of safety by strength reduction", "slope", false,
         declare_far_field_study<declare_slope>, run_far_field_study<run_slope>, nullptr},
        {"site response", "all-FE: a soil column on rock under vertically incident shear waves",
         "site response", false, declare_far_field_study<declare_site_response>,
         run_far_field_study<run_site_response>, nullptr},
        {"embankment", "all-FE: an embankment on layered ground under seismic input", "embankment", false,
         declare_far_field_study<declare_embankment>, run_far_field_study<run_embankment>, nullptr},
        {"coupled wave bar",
         "coupled: a P pulse through far field - DEM zone - far field, swept over the overlap band",
         "coupled wave bar", false, declare_far_field_study<coupled::declare_wave_bar_study>,
         run_far_field_study<coupled::run_wave_bar_study>, nullptr},
        {"coupled column",
         "coupled: a soil column on rock, its middle third DEM, under a shear pulse and a scaled record",
         "coupled column", false, declare_far_field_study<coupled::declare_column_study>,
         run_far_field_study<coupled::run_column_study>, nullptr},
    };
    return registry;
  }

  std::vector<int> StudyEntry::dimensions() const
  {
    std::vector<int> dims;
    for (const int dim : {2, 3})
      if (run(dim))
        dims.push_back(dim);
    return dims;
  }

  std::string StudyEntry::dimensions_text() const
  {
    std::string text;
    for (const int dim : dimensions())
      text += (text.empty() ? "" : ", ") + std::to_string(dim) + "D";
    return text;
  }

  std::string StudyEntry::reference_file(const int dim) const
  {
    std::string file = name;
    std::replace(file.begin(), file.end(), ' ', '_');
    return file + "_" + std::to_string(dim) + "d.txt";
  }

  const StudyEntry *find_study(const std::string &name)
  {
    for (const auto &entry : study_registry())
      if (entry.name == name)
        return &entry;
    return nullptr;
  }

  std::string study_names(const std::string &separator, const std::string &quote, const int dim)
  {
    std::string names;
    for (const auto &entry : study_registry())
      if (dim == 0 || entry.run(dim))
        names += (names.empty() ? "" : separator) + quote + entry.name + quote;
    return names;
  }

  void print_study_list(std::ostream &out)
  {
    std::size_t width = 0;
    for (const auto &entry : study_registry())
      width = std::max(width, entry.name.size());
    for (const auto &entry : study_registry())
      {
        std::ostringstream line; // (the caller's stream keeps its format flags)
        line << std::left << std::setw(static_cast<int>(width) + 2) << entry.name << std::setw(8)
             << entry.dimensions_text() << "  " << entry.summary << "\n";
        out << line.str();
      }
  }

  void print_reference_list(std::ostream &out)
  {
    for (const auto &entry : study_registry())
      for (const int dim : entry.dimensions())
        out << entry.name << "\t" << dim << "\t" << entry.reference_file(dim) << "\n";
  }
} // namespace studies
