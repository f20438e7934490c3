// Georeference sidecars read in one place, checked against each other and the config.

#include "citylod/tiler/georef.h"

#include <cmath>

#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include "city_fixture.h"

namespace citylod::tiler
{
namespace
{

namespace fs = std::filesystem;

std::string wkt_of(int epsg)
{
    OGRSpatialReference srs;
    EXPECT_EQ(srs.importFromEPSG(epsg), OGRERR_NONE);
    char* wkt = nullptr;
    srs.exportToWkt(&wkt);
    std::string text(wkt);
    CPLFree(wkt);
    return text;
}

struct GeorefExport
{
    testing::ScratchDir dir;
    CityInputSpec spec;
    GeorefExport()
    {
        testing::write_text(dir.path() / "Data" / "Tile_+000_+000" / "Tile_+000_+000.obj",
                            testing::kTriangleObj);
        spec.input = dir.path();
    }
    void metadata(const std::string& srs, const std::string& origin)
    {
        std::string xml =
            "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<ModelMetadata version=\"1\">\n<SRS>" +
            srs + "</SRS>\n";
        if (!origin.empty())
        {
            xml += "<SRSOrigin>" + origin + "</SRSOrigin>\n";
        }
        testing::write_text(dir.path() / "metadata.xml", xml + "</ModelMetadata>\n");
    }
};

TEST(Georef, ContextCaptureMetadataWithEpsgAndOrigin)
{
    GeorefExport e;
    e.metadata("EPSG:7415", "84000,447000,-1.5");
    Result<GeoReference> georef = resolve_georeference(e.spec);
    ASSERT_TRUE(georef) << georef.status.detail;
    EXPECT_EQ(georef->epsg, 7415);
    EXPECT_FALSE(georef->local);
    EXPECT_EQ(georef->origin, (std::array<double, 3>{84000.0, 447000.0, -1.5}));
    EXPECT_NE(georef->crs_wkt.find("Amersfoort"), std::string::npos);
    EXPECT_EQ(georef->source.filename(), "metadata.xml");
}

TEST(Georef, MetadataWithWktAndWithoutOrigin)
{
    GeorefExport e;
    e.metadata(wkt_of(32631), "");
    Result<GeoReference> georef = resolve_georeference(e.spec);
    ASSERT_TRUE(georef) << georef.status.detail;
    EXPECT_EQ(georef->epsg, 32631);
    EXPECT_EQ(georef->origin, (std::array<double, 3>{0.0, 0.0, 0.0}));
}

TEST(Georef, EnuFrameUsesTheTangentPoint)
{
    GeorefExport e;
    e.metadata("ENU:52.0,4.36", "0,0,0");
    Result<GeoReference> georef = resolve_georeference(e.spec);
    ASSERT_TRUE(georef) << georef.status.detail;
    EXPECT_TRUE(georef->enu);
    Result<Wgs84Converter> converter = Wgs84Converter::create(*georef);
    ASSERT_TRUE(converter) << converter.status.detail;
    auto at_origin = converter->to_wgs84({0.0, 0.0, 0.0});
    ASSERT_TRUE(at_origin);
    EXPECT_NEAR((*at_origin)[0], 4.36, 1e-12);
    EXPECT_NEAR((*at_origin)[1], 52.0, 1e-12);
    auto east = converter->to_wgs84({1000.0, 0.0, 0.0});
    ASSERT_TRUE(east);
    // 1 km east at 52 degrees north is about 0.0146 degrees of longitude.
    EXPECT_NEAR((*east)[0] - 4.36, 1000.0 / (111320.0 * std::cos(52.0 * M_PI / 180.0)), 2e-4);
    EXPECT_NEAR((*east)[1], 52.0, 1e-3);
}

TEST(Georef, ProjectedCrsConvertsToWgs84)
{
    GeorefExport e;
    e.metadata("EPSG:28992", "85000,447000,0");
    Result<GeoReference> georef = resolve_georeference(e.spec);
    ASSERT_TRUE(georef);
    Result<Wgs84Converter> converter = Wgs84Converter::create(*georef);
    ASSERT_TRUE(converter) << converter.status.detail;
    auto delft = converter->to_wgs84({85000.0, 447000.0, 3.0});
    ASSERT_TRUE(delft);
    EXPECT_NEAR((*delft)[0], 4.36, 0.01);  // Delft
    EXPECT_NEAR((*delft)[1], 52.01, 0.01);
    EXPECT_EQ((*delft)[2], 3.0);
}

TEST(Georef, MissingGeoreferenceIsAnErrorUnlessLocalIsAllowed)
{
    GeorefExport e;
    Result<GeoReference> missing = resolve_georeference(e.spec);
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.status.detail.find("no georeference"), std::string::npos);
    EXPECT_EQ(missing.status.detail.find('\n'), std::string::npos);
    e.spec.allow_local = true;
    Result<GeoReference> local = resolve_georeference(e.spec);
    ASSERT_TRUE(local);
    EXPECT_TRUE(local->local);
    EXPECT_FALSE(Wgs84Converter::create(*local));
    // The config alone is enough.
    e.spec.allow_local = false;
    e.spec.crs = "EPSG:32631";
    e.spec.origin = std::array<double, 3>{600000.0, 5800000.0, 0.0};
    Result<GeoReference> config = resolve_georeference(e.spec);
    ASSERT_TRUE(config) << config.status.detail;
    EXPECT_EQ(config->epsg, 32631);
    EXPECT_EQ(config->origin[1], 5800000.0);
}

TEST(Georef, ContradictionsNameTheFile)
{
    GeorefExport e;
    e.metadata("EPSG:7415", "84000,447000,0");
    e.spec.crs = "EPSG:32631";
    Result<GeoReference> crs = resolve_georeference(e.spec);
    ASSERT_FALSE(crs);
    EXPECT_NE(crs.status.detail.find("contradictory"), std::string::npos);
    EXPECT_NE(crs.status.detail.find("metadata.xml"), std::string::npos);

    e.spec.crs = "EPSG:7415";  // same CRS: fine
    EXPECT_TRUE(resolve_georeference(e.spec));
    e.spec.origin = std::array<double, 3>{84000.0, 447001.0, 0.0};
    Result<GeoReference> origin = resolve_georeference(e.spec);
    ASSERT_FALSE(origin);
    EXPECT_NE(origin.status.detail.find("origin"), std::string::npos);

    // Two sidecars of one folder that disagree.
    GeorefExport two;
    two.metadata("EPSG:28992", "85000,447000,0");
    testing::write_text(two.dir.path() / "city_offset.xyz", "85000.000 447100.000 0.000\n");
    Result<GeoReference> sidecars = resolve_georeference(two.spec);
    ASSERT_FALSE(sidecars);
    EXPECT_NE(sidecars.status.detail.find("city_offset.xyz"), std::string::npos);
}

TEST(Georef, UnknownOrUnusableCrsIsRefused)
{
    GeorefExport e;
    e.metadata("EPSG:999999", "0,0,0");
    Result<GeoReference> unknown = resolve_georeference(e.spec);
    ASSERT_FALSE(unknown);
    EXPECT_NE(unknown.status.detail.find("metadata.xml"), std::string::npos);
    EXPECT_NE(unknown.status.detail.find("EPSG:999999"), std::string::npos);

    e.metadata("EPSG:4326", "0,0,0");
    Result<GeoReference> geographic = resolve_georeference(e.spec);
    ASSERT_FALSE(geographic);
    EXPECT_NE(geographic.status.detail.find("geographic"), std::string::npos);

    e.metadata("EPSG:7415", "84000;447000");
    Result<GeoReference> origin = resolve_georeference(e.spec);
    ASSERT_FALSE(origin);
    EXPECT_NE(origin.status.detail.find("SRSOrigin"), std::string::npos);

    testing::write_text(e.dir.path() / "metadata.xml", "<ModelMetadata><SRS>EPSG:7415</SR");
    Result<GeoReference> broken = resolve_georeference(e.spec);
    ASSERT_FALSE(broken);
    EXPECT_NE(broken.status.detail.find("metadata.xml"), std::string::npos);
}

TEST(Georef, Pix4dOffsetAndProjection)
{
    GeorefExport e;
    testing::write_text(e.dir.path() / "block_offset.xyz", "85000.000 447000.000 12.000\n");
    testing::write_text(e.dir.path() / "block_wkt.prj", wkt_of(28992));
    Result<GeoReference> georef = resolve_georeference(e.spec);
    ASSERT_TRUE(georef) << georef.status.detail;
    EXPECT_EQ(georef->epsg, 28992);
    EXPECT_EQ(georef->origin, (std::array<double, 3>{85000.0, 447000.0, 12.0}));

    fs::remove(e.dir.path() / "block_wkt.prj");
    Result<GeoReference> no_crs = resolve_georeference(e.spec);
    ASSERT_FALSE(no_crs);
    EXPECT_NE(no_crs.status.detail.find("block_offset.xyz"), std::string::npos);
}

TEST(Georef, OpenDroneMapCoordsFile)
{
    testing::ScratchDir dir;
    testing::write_text(dir.path() / "odm_texturing" / "odm_textured_model_geo.obj",
                        testing::kTriangleObj);
    testing::write_text(dir.path() / "odm_georeferencing" / "coords.txt",
                        "WGS84 UTM 31N\n594000 5812000\n12.5 -3.2 40.1\n");
    CityInputSpec spec;
    spec.input = dir.path() / "odm_texturing" / "odm_textured_model_geo.obj";
    Result<GeoReference> georef = resolve_georeference(spec);
    ASSERT_TRUE(georef) << georef.status.detail;
    EXPECT_EQ(georef->epsg, 32631);
    EXPECT_EQ(georef->origin, (std::array<double, 3>{594000.0, 5812000.0, 0.0}));

    testing::write_text(dir.path() / "odm_georeferencing" / "coords.txt",
                        "WGS84 UTM 31N\nnot numbers\n");
    Result<GeoReference> bad = resolve_georeference(spec);
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.status.detail.find("coords.txt:2"), std::string::npos);
}

}  // namespace
}  // namespace citylod::tiler
