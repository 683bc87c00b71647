// Rollout frames draw what they claim where the camera sees it, and rollout videos decode back to the
// frames that were written (count, size, codec, and colours within the codec's loss).
#include <gtest/gtest.h>

#include <filesystem>

#include "picture.h"
#ifdef EQUIVBENCH_WITH_VIDEO
#include "video.h"
extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
}
#endif

using namespace equivbench;
namespace fs = std::filesystem;

namespace {

// Looking along +y from y = -1: world (x, 0, z) lands at pixel (cx + f x, cy - f z).
Camera looking_along_y() {
  Camera c;
  c.eye = {0, -1, 0};
  c.target = {0, 0, 0};
  c.up = {0, 0, 1};
  c.width = c.height = 128;
  return c;
}

std::array<int, 3> pixel(const RgbImage& im, int x, int y) {
  const uint8_t* p = &im.rgb[3 * (static_cast<size_t>(y) * im.width + x)];
  return {p[0], p[1], p[2]};
}

}  // namespace

TEST(RolloutFrame, DrawsTheEffectorsTheCloudAndTheCaptionWhereTheCameraSeesThem) {
  const Camera cam = looking_along_y();
  const CameraModel model(cam);
  Observation obs;
  obs.ee_pos = {0, 0, 0, 0.1f, 0, 0};
  obs.gripper = {1, 0};            // the first closed, the second open
  obs.points = {-0.1f, 0, -0.1f};  // one observed point, down-left of the centre
  const RgbImage im = rollout_frame(cam, nullptr, obs, 3, 50, 0.5);
  ASSERT_EQ(im.width, 128);
  ASSERT_EQ(im.height, 128);
  const int cx = 64, cy = 64, off = static_cast<int>(std::lround(model.focal * 0.1));
  EXPECT_EQ(pixel(im, cx, cy), (std::array<int, 3>{220, 30, 30}));             // closed: filled
  EXPECT_EQ(pixel(im, cx + off, cy), (std::array<int, 3>{255, 255, 255}));     // open: a ring, empty inside
  EXPECT_EQ(pixel(im, cx + off + 5, cy), (std::array<int, 3>{30, 60, 220}));   // ... of the second colour
  EXPECT_EQ(pixel(im, cx - off, cy + off), (std::array<int, 3>{30, 30, 30}));  // the observed point
  int ink = 0;                                                                 // the caption in the top-left corner
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 128; ++x) ink += pixel(im, x, y)[0] < 100;
  EXPECT_GT(ink, 40);
  int ink_below = 0;
  for (int y = 12; y < 40; ++y)
    for (int x = 0; x < 128; ++x) ink_below += pixel(im, x, y)[0] < 100;
  EXPECT_EQ(ink_below, 0);
}

#ifdef EQUIVBENCH_WITH_VIDEO
TEST(RolloutVideo, DecodesBackToTheFramesWritten) {
  const fs::path path = fs::temp_directory_path() / ("eb_video_" + std::to_string(::getpid()) + ".webm");
  std::vector<RgbImage> frames;
  for (int i = 0; i < 12; ++i) {  // a grey level that rises frame by frame
    RgbImage f{65, 48, std::vector<uint8_t>(65 * 48 * 3, static_cast<uint8_t>(20 * i))};
    frames.push_back(f);
  }
  ASSERT_TRUE(write_webm(path.string(), frames, 5).ok);
  EXPECT_FALSE(fs::exists(path.string() + ".partial"));
  AVFormatContext* fmt = nullptr;
  ASSERT_EQ(avformat_open_input(&fmt, path.c_str(), nullptr, nullptr), 0);
  ASSERT_GE(avformat_find_stream_info(fmt, nullptr), 0);
  ASSERT_EQ(fmt->nb_streams, 1u);
  const AVCodecParameters* par = fmt->streams[0]->codecpar;
  EXPECT_EQ(par->codec_id, AV_CODEC_ID_VP9);
  EXPECT_EQ(par->width, 64);  // cropped to an even size
  EXPECT_EQ(par->height, 48);
  const AVCodec* dec = avcodec_find_decoder(par->codec_id);
  AVCodecContext* ctx = avcodec_alloc_context3(dec);
  avcodec_parameters_to_context(ctx, par);
  ASSERT_EQ(avcodec_open2(ctx, dec, nullptr), 0);
  AVPacket* pkt = av_packet_alloc();
  AVFrame* frame = av_frame_alloc();
  std::vector<int> luma;
  auto drain = [&] {
    while (avcodec_receive_frame(ctx, frame) == 0) luma.push_back(frame->data[0][24 * frame->linesize[0] + 32]);
  };
  while (av_read_frame(fmt, pkt) >= 0) {
    avcodec_send_packet(ctx, pkt);
    av_packet_unref(pkt);
    drain();
  }
  avcodec_send_packet(ctx, nullptr);
  drain();
  av_frame_free(&frame);
  av_packet_free(&pkt);
  avcodec_free_context(&ctx);
  avformat_close_input(&fmt);
  fs::remove(path);
  ASSERT_EQ(luma.size(), frames.size());
  for (size_t i = 0; i < luma.size(); ++i) {
    const double expected = 16 + 219.0 * (20 * i) / 255;  // BT.601 studio range of grey 20 i
    EXPECT_NEAR(luma[i], expected, 6) << "frame " << i;
  }
}

TEST(RolloutVideo, RefusesFramesOfDifferentSizesAndLeavesNoFile) {
  const fs::path path = fs::temp_directory_path() / ("eb_video_bad_" + std::to_string(::getpid()) + ".webm");
  std::vector<RgbImage> frames = {RgbImage{32, 32, std::vector<uint8_t>(32 * 32 * 3, 0)},
                                  RgbImage{16, 16, std::vector<uint8_t>(16 * 16 * 3, 0)}};
  const Status s = write_webm(path.string(), frames, 5);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find(path.string()), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("frame 1"), std::string::npos) << s.message;
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path.string() + ".partial"));
  EXPECT_FALSE(write_webm(path.string(), {}, 5).ok);
}
#endif
