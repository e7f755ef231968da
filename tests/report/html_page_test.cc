// The report page builder: escaping, base64, tables and embedded figures.

#include <gtest/gtest.h>

#include <string>

#include "seqmatchnet/plot/line_plot.h"
#include "seqmatchnet/report/html_page.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

using report::base64;
using report::escape_html;
using report::HtmlPage;

using test::count_of;

TEST(HtmlPage, Base64MatchesTheRfc4648TestVectors) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foob"), "Zm9vYg==");
  EXPECT_EQ(base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64(std::string("\x00\xff\xfe", 3)), "AP/+");
}

TEST(HtmlPage, EscapesMarkupInEveryPieceOfText) {
  EXPECT_EQ(escape_html("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
  HtmlPage page("<run>", "dir & more");
  page.heading("R<1>");
  page.paragraph("x < y");
  page.table({"<h>"}, {{"<c>"}});
  page.preformatted("key: <value>", "config.yaml");
  const std::string html = page.html();
  EXPECT_EQ(html.find("<run>"), std::string::npos);
  EXPECT_EQ(html.find("<c>"), std::string::npos);
  EXPECT_NE(html.find("&lt;run&gt;"), std::string::npos);
  EXPECT_NE(html.find("dir &amp; more"), std::string::npos);
  EXPECT_NE(html.find("key: &lt;value&gt;"), std::string::npos);
}

TEST(HtmlPage, IsOneDocumentWithContentsNumbersAlignedAndNoExternalAssets) {
  HtmlPage page("demo: train");
  page.heading("Results");
  page.table({"method", "R@1"}, {{"raw", "0.412"}, {"trained", "0.780"}, {"short row"}});
  page.heading("Configuration");
  const std::string html = page.html();
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(count_of(html, "<html"), 1u);
  EXPECT_EQ(count_of(html, "</html>"), 1u);
  EXPECT_NE(html.find("<a href=\"#s1\">Results</a><a href=\"#s2\">Configuration</a>"), std::string::npos);
  EXPECT_NE(html.find("<td class=\"num\">0.780</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>raw</td>"), std::string::npos);
  EXPECT_EQ(count_of(html, "<tr>"), 4u);  // header + 3 rows, the short one padded
  EXPECT_EQ(count_of(html, "<td"), 6u);
  for (const char* external : {"http://", "https://", "<script", "<link", "src=\"/", "url("})
    EXPECT_EQ(html.find(external), std::string::npos) << external;
}

class HtmlPageFigures : public test::TempFolderTest {
 protected:
  HtmlPageFigures() : TempFolderTest("html_page_") {}
};

TEST_F(HtmlPageFigures, EmbedsTheFigureFileBytesAsADataUri) {
  const std::string png = path("curve.png");
  plot::write_line_plot(png, {{"a", {1, 2, 3}, {0.1, 0.5, 0.3}}});
  HtmlPage page("t");
  page.image_file(png, "a <curve>");
  const std::string html = page.html();
  EXPECT_NE(html.find("src=\"data:image/png;base64," + base64(test::read_file(png)) + "\""), std::string::npos);
  EXPECT_NE(html.find("<figcaption>a &lt;curve&gt;</figcaption>"), std::string::npos);
}

TEST_F(HtmlPageFigures, AMissingOrForeignFigureIsAUserErrorNamingIt) {
  HtmlPage page("t");
  EXPECT_NE(test::user_error_message([&] { page.image_file(path("none.png"), "x"); }).find(path("none.png")),
            std::string::npos);
  const std::string text = write_file("notes.txt", "hello");
  EXPECT_NE(test::user_error_message([&] { page.image_file(text, "x"); }).find("notes.txt: a report embeds .png or .svg"),
            std::string::npos);
}

}  // namespace
}  // namespace seqmatchnet
