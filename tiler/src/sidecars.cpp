#include "detail/sidecars.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include <cpl_minixml.h>

#include "detail/crs.h"
#include "detail/gdal_util.h"

namespace citylod::tiler::detail
{
namespace
{

namespace fs = std::filesystem;

Result<std::string> read_text(const fs::path& file)
{
    std::ifstream in(file, std::ios::binary);
    if (!in)
    {
        return Status::error(Errc::io_error, file.string() + ": cannot open");
    }
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad())
    {
        return Status::error(Errc::io_error, file.string() + ": read error");
    }
    return text.str();
}

struct XmlTree
{
    CPLXMLNode* root = nullptr;
    XmlTree(const XmlTree&) = delete;
    XmlTree& operator=(const XmlTree&) = delete;
    explicit XmlTree(CPLXMLNode* node) : root(node) {}
    ~XmlTree()
    {
        if (root != nullptr)
        {
            CPLDestroyXMLNode(root);
        }
    }
};

std::vector<std::string> split_numbers(const std::string& text)
{
    std::vector<std::string> parts;
    std::string current;
    for (char c : text)
    {
        if (c == ',' || c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == ';')
        {
            if (!current.empty())
            {
                parts.push_back(current);
                current.clear();
            }
        }
        else
        {
            current += c;
        }
    }
    if (!current.empty())
    {
        parts.push_back(current);
    }
    return parts;
}

bool parse_number(const std::string& text, double& value)
{
    const char* begin = text.data();
    const char* end = text.data() + text.size();
    if (begin != end && *begin == '+')
    {
        ++begin;
    }
    const auto [ptr, ec] = std::from_chars(begin, end, value);
    return ec == std::errc() && ptr == end && std::isfinite(value);
}

std::vector<fs::path> files_ending_with(const fs::path& folder, const std::string& suffix)
{
    std::vector<fs::path> found;
    std::error_code ec;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    {
        const std::string name = it->path().filename().string();
        if (it->is_regular_file(ec) && name.size() >= suffix.size() &&
            name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
        {
            found.push_back(it->path());
        }
    }
    std::sort(found.begin(), found.end());
    return found;
}

bool is_file(const fs::path& path)
{
    std::error_code ec;
    return fs::is_regular_file(path, ec);
}

}  // namespace

bool parse_triplet(const std::string& text, std::array<double, 3>& value)
{
    const std::vector<std::string> parts = split_numbers(text);
    if (parts.size() != 3)
    {
        return false;
    }
    for (std::size_t i = 0; i < 3; ++i)
    {
        if (!parse_number(parts[i], value[i]))
        {
            return false;
        }
    }
    return true;
}

Result<SidecarGeoref> read_metadata_xml(const fs::path& file)
{
    Result<std::string> text = read_text(file);
    if (!text)
    {
        return text.status;
    }
    GdalErrorScope errors;
    XmlTree tree(CPLParseXMLString(text->c_str()));
    if (tree.root == nullptr)
    {
        return Status::error(Errc::parse_error,
                             file.string() + ": not well-formed XML" + errors.suffix());
    }
    const CPLXMLNode* model = CPLGetXMLNode(tree.root, "=ModelMetadata");
    if (model == nullptr)
    {
        return Status::error(Errc::parse_error, file.string() +
                                                    ": no <ModelMetadata> element (not a "
                                                    "ContextCapture / DJI Terra metadata file)");
    }
    SidecarGeoref georef;
    georef.file = file;
    const char* srs = CPLGetXMLValue(model, "SRS", nullptr);
    if (srs == nullptr || trim(srs).empty())
    {
        return Status::error(Errc::parse_error, file.string() + ": no <SRS> in <ModelMetadata>");
    }
    georef.crs = trim(srs);
    const char* origin = CPLGetXMLValue(model, "SRSOrigin", nullptr);
    if (origin != nullptr)
    {
        std::array<double, 3> value{};
        if (!parse_triplet(origin, value))
        {
            return Status::error(Errc::parse_error, file.string() + ": bad <SRSOrigin> '" +
                                                        trim(origin) + "' (expected x,y,z)");
        }
        georef.origin = value;
    }
    else
    {
        georef.origin = std::array<double, 3>{0.0, 0.0, 0.0};
    }
    return georef;
}

Result<SidecarGeoref> read_pix4d_offset(const fs::path& offset_file, const fs::path& prj)
{
    Result<std::string> text = read_text(offset_file);
    if (!text)
    {
        return text.status;
    }
    SidecarGeoref georef;
    georef.file = offset_file;
    std::array<double, 3> value{};
    if (!parse_triplet(*text, value))
    {
        return Status::error(Errc::parse_error,
                             offset_file.string() + ": expected three numbers 'x y z'");
    }
    georef.origin = value;
    if (!prj.empty())
    {
        Result<std::string> wkt = read_text(prj);
        if (!wkt)
        {
            return wkt.status;
        }
        if (trim(*wkt).empty())
        {
            return Status::error(Errc::parse_error, prj.string() + ": empty projection file");
        }
        georef.crs = trim(*wkt);
        georef.file = prj;
    }
    return georef;
}

Result<SidecarGeoref> read_odm_coords(const fs::path& file)
{
    Result<std::string> text = read_text(file);
    if (!text)
    {
        return text.status;
    }
    std::istringstream lines(*text);
    std::string header;
    std::string offset;
    std::getline(lines, header);
    std::getline(lines, offset);
    SidecarGeoref georef;
    georef.file = file;
    georef.crs = trim(header);
    if (georef.crs.empty())
    {
        return Status::error(Errc::parse_error,
                             file.string() + ":1: expected the CRS (e.g. 'WGS84 UTM 32N')");
    }
    const std::vector<std::string> parts = split_numbers(offset);
    std::array<double, 3> value{0.0, 0.0, 0.0};
    if (parts.size() < 2 || parts.size() > 3 || !parse_number(parts[0], value[0]) ||
        !parse_number(parts[1], value[1]) ||
        (parts.size() == 3 && !parse_number(parts[2], value[2])))
    {
        return Status::error(Errc::parse_error,
                             file.string() + ":2: expected the offset 'x y' of the model");
    }
    georef.origin = value;
    return georef;
}

Result<std::vector<SidecarGeoref>> find_sidecars(const std::vector<fs::path>& folders)
{
    for (const fs::path& folder : folders)
    {
        std::vector<SidecarGeoref> found;
        for (const char* name : {"metadata.xml", "Metadata.xml"})
        {
            if (is_file(folder / name))
            {
                Result<SidecarGeoref> georef = read_metadata_xml(folder / name);
                if (!georef)
                {
                    return georef.status;
                }
                found.push_back(std::move(*georef));
                break;
            }
        }
        const std::vector<fs::path> offsets = files_ending_with(folder, "_offset.xyz");
        if (offsets.size() > 1)
        {
            return Status::error(Errc::parse_error,
                                 folder.string() + ": several Pix4D offset files (" +
                                     offsets[0].filename().string() + ", " +
                                     offsets[1].filename().string() + "): keep one");
        }
        if (offsets.size() == 1)
        {
            const std::string name = offsets[0].filename().string();
            const fs::path wkt_prj =
                folder /
                (name.substr(0, name.size() - std::string("_offset.xyz").size()) + "_wkt.prj");
            fs::path prj;
            if (is_file(wkt_prj))
            {
                prj = wkt_prj;
            }
            else if (const std::vector<fs::path> prjs = files_ending_with(folder, ".prj");
                     prjs.size() == 1)
            {
                prj = prjs[0];
            }
            Result<SidecarGeoref> georef = read_pix4d_offset(offsets[0], prj);
            if (!georef)
            {
                return georef.status;
            }
            found.push_back(std::move(*georef));
        }
        for (const char* name : {"odm_georeferencing/coords.txt",
                                 "odm_georeferencing/odm_georeferencing_model_geo.txt"})
        {
            if (is_file(folder / name))
            {
                Result<SidecarGeoref> georef = read_odm_coords(folder / name);
                if (!georef)
                {
                    return georef.status;
                }
                found.push_back(std::move(*georef));
                break;
            }
        }
        if (!found.empty())
        {
            return found;
        }
    }
    return std::vector<SidecarGeoref>{};
}

}  // namespace citylod::tiler::detail
