// robot_sim: the whole grasping robot at its protocols, from one world, so that the part that
// runs on the robot (config/grasp_robot.yaml) runs here unmodified. One scene file (the scene
// files of sim.StereoScene) gives the stereo head's images, served as two raw gray8 camera
// streams on loopback TCP that vision.Camera opens with a GStreamer pipeline (tcpclientsrc !
// rawvideoparse ! appsink); the WSG 50 protocol (the wsg50 simulator library) for the fingers,
// holding the scene object between them as wide as the arm's grasp finds it (sim/robot_grasp.h)
// and as compliant as sim.Gripper's contact (its finger stiffness in series); and the DSACON32
// protocol (the dsacon simulator library) showing the contact patch that the gripper's force
// presses into both pads. At the end it prints the ground truth: the true contact error.
#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>

#include "common/loopback_tcp.h"
#include "common/sim_tool.h"
#include "gripper/wsg50_sim.h"
#include "mca/config.h"
#include "mca/thread.h"
#include "sim/robot_grasp.h"
#include "sim/stereo_scene.h"
#include "tactile/dsacon_sim.h"
#include "vision/stereo_rig.h"

namespace po = boost::program_options;
using Clock = std::chrono::steady_clock;

namespace {

// One camera's stream: a listening socket on 127.0.0.1 and at most one client, which gets
// every frame whole (raw gray8, width x height bytes, no header).
class StreamServer {
 public:
  explicit StreamServer(int port) {
    const mca::device::LoopbackListener l = mca::device::listen_loopback(port, 4);
    fd_ = l.fd;
    port_ = l.port;
    fcntl(fd_, F_SETFL, fcntl(fd_, F_GETFL) | O_NONBLOCK);
  }
  ~StreamServer() {
    if (client_ >= 0) close(client_);
    if (fd_ >= 0) close(fd_);
  }
  int port() const { return port_; }
  uint64_t clients() const { return clients_; }
  // Takes a waiting client (a newer one replaces the current), then sends the frame to it.
  void send_frame(const cv::Mat& m) {
    for (int c; (c = accept(fd_, nullptr, nullptr)) >= 0;) {
      if (client_ >= 0) close(client_);
      client_ = c, ++clients_;
      timeval tv{1, 0};  // a client that stops reading is dropped after a second
      setsockopt(client_, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
    }
    if (client_ < 0) return;
    const auto* p = m.ptr<uint8_t>();
    for (size_t left = m.total(); left > 0;) {
      const ssize_t w = ::send(client_, p, left, MSG_NOSIGNAL);
      if (w <= 0) {
        close(client_), client_ = -1;
        return;
      }
      p += w, left -= size_t(w);
    }
  }

 private:
  int fd_ = -1, client_ = -1, port_ = 0;
  uint64_t clients_ = 0;
};

struct Options {
  std::string scene = "config/scenes/two_objects.yaml", rig, points;
  int left_port = 5600, right_port = 5601, wsg_port = 5100, dsacon_port = 5000;
  double fps = 30, seconds = 0, stiffness_n_per_m = 1500, noise = -1;
  mca::sim::RobotGraspSpec grasp;
};

bool parse(int argc, char** argv, Options& o, int& rc) {
  po::options_description opts("Options");
  opts.add_options()("help,h", "show this help")("scene", po::value(&o.scene), "scene file (as sim.StereoScene's; default config/scenes/two_objects.yaml)")(
      "rig", po::value(&o.rig), "calibration file for the cameras (default: the scene head's nominal pinhole)")(
      "left-port", po::value(&o.left_port), "TCP port of the left camera's stream (default 5600; 0 = any free)")(
      "right-port", po::value(&o.right_port), "TCP port of the right camera's stream (default 5601; 0 = any free)")(
      "wsg-port", po::value(&o.wsg_port), "TCP port of the WSG 50 protocol (default 5100; 0 = any free)")(
      "dsacon-port", po::value(&o.dsacon_port), "TCP port of the DSACON32 protocol (default 5000; 0 = any free)")(
      "fps", po::value(&o.fps), "camera frame rate (default 30)")("noise", po::value(&o.noise), "image noise, grey levels (default: the scene file's)")(
      "grasp", po::value(&o.points), "the arm's grasp points X0,Y0,Z0,X1,Y1,Z1 (head frame, m; e.g. the vision part's plan)")(
      "object", po::value(&o.grasp.object), "without --grasp: index of the object the arm grasps (default 0)")(
      "closing-deg", po::value(&o.grasp.closing_deg), "without --grasp: closing line against the object's x axis, degrees (default 0)")(
      "error-u", po::value(&o.grasp.error_u_mm), "the arm's positioning error along the object, mm (default 0)")(
      "error-v", po::value(&o.grasp.error_v_mm), "the arm's positioning error downwards, mm (default 0)")(
      "stiffness", po::value(&o.stiffness_n_per_m), "contact stiffness per finger, N/m (default 1500, as sim.Gripper)")(
      "seconds", po::value(&o.seconds), "stop after this long (default: until SIGINT or SIGTERM)");
  po::variables_map vm;
  if (!mca::tools::parse_command_line("robot_sim", argc, argv, opts,
                                      "Usage: robot_sim [--scene FILE] [--left-port N --right-port N --wsg-port N --dsacon-port N] [--error-u MM] [--seconds S]\n"
                                      "Simulates the grasping robot at its protocols, from one scene, on 127.0.0.1: two cameras (raw gray8\n"
                                      "streams over TCP; it prints the vision.Camera pipeline of each), a WSG 50 gripper and a DSACON32\n"
                                      "tactile controller whose frames show the fingers' contact with the scene's object. The arm has no\n"
                                      "driver: it holds the gripper at fixed grasp points (--grasp), else across an object (--object,\n"
                                      "--closing-deg), with a "
                                      "positioning error (--error-u, --error-v). Ends on SIGINT/SIGTERM or --seconds and prints the\n"
                                      "ground truth (true contact error). docs/hardware.md.\n",
                                      vm, rc))
    return false;
  for (int p : {o.left_port, o.right_port, o.wsg_port, o.dsacon_port})
    if (p < 0 || p > 65535) return std::cerr << "robot_sim: port " << p << " out of range 0..65535\n", rc = 2, false;
  if (!o.points.empty()) {
    std::istringstream in(o.points);
    double v[6];
    char sep = ',';
    bool ok = true;
    for (int i = 0; i < 6 && ok; ++i) ok = (i == 0 || ((in >> sep) && sep == ',')) && (in >> v[i]) && std::isfinite(v[i]);
    if (!ok || !(in >> std::ws).eof() || !(v[2] > 0 && v[5] > 0))
      return std::cerr << "robot_sim: --grasp expects six numbers X0,Y0,Z0,X1,Y1,Z1 (m, head frame, Z > 0), got '" << o.points << "'\n", rc = 2, false;
    o.grasp.at_points = true;
    o.grasp.points[0] = {v[0], v[1], v[2]};
    o.grasp.points[1] = {v[3], v[4], v[5]};
  }
  if (!(o.fps > 0 && o.fps <= 200)) return std::cerr << "robot_sim: --fps must be in (0, 200]\n", rc = 2, false;
  if (!(o.stiffness_n_per_m >= 10)) return std::cerr << "robot_sim: --stiffness must be at least 10 N/m\n", rc = 2, false;
  return true;
}

// The head pose over the table as a frames file states it (config/frames/*.yaml: wcs_hcs,
// the head's axes and origin in the table frame).
std::string head_pose(const mca::sim::StereoScene& scene) {
  const cv::Matx33d R = scene.table_to_head_rotation();  // x_head = R x_table + t
  const cv::Vec3d t = scene.table_to_head_translation();
  const cv::Matx33d Rt = R.t();
  const cv::Vec3d o = -(Rt * t);
  std::ostringstream s;
  s << std::setprecision(6) << "wcs_hcs: {translation: [" << o[0] << ", " << o[1] << ", " << o[2] << "], rotation: [";
  for (int i = 0; i < 9; ++i) s << (i ? ", " : "") << Rt.val[i];
  s << "]}";
  return s.str();
}

std::string pipeline(int port, cv::Size s, double fps) {
  return "tcpclientsrc host=127.0.0.1 port=" + std::to_string(port) + " ! rawvideoparse width=" + std::to_string(s.width) +
         " height=" + std::to_string(s.height) + " format=gray8 framerate=" + std::to_string(int(std::lround(fps))) +
         "/1 ! videoconvert ! appsink max-buffers=1 drop=true sync=false";
}

// Renders both cameras at the frame rate and streams them until `stop`.
void camera_loop(const mca::sim::StereoScene& scene, StreamServer& l, StreamServer& r, double fps, const std::atomic<bool>& stop) {
  cv::Mat left(scene.spec().head.size, CV_8UC1), right(scene.spec().head.size, CV_8UC1);
  const auto period = std::chrono::nanoseconds(int64_t(1e9 / fps));
  auto next = Clock::now();
  for (uint64_t i = 0; !stop.load(); ++i) {
    scene.frame(left, right, i);
    l.send_frame(left);
    r.send_frame(right);
    next += period;
    if (next < Clock::now()) next = Clock::now();  // fell behind: no burst to catch up
    std::this_thread::sleep_until(next);
  }
}

// The contact the run ended with and the one it first made (sim.Gripper's ground truth).
struct Truth {
  double first = -1, last = -1, max_force = 0;
  uint64_t contact_samples = 0;
};

// The world's step until a stop signal or `seconds`: the gripper's force presses each finger's
// contact into its pad.
Truth run_world(const mca::sim::RobotGrasp& grasp, const mca::gripper::Wsg50Simulator& wsg, mca::tactile::Dsacon32Simulator& dsacon,
                const sigset_t& set, double seconds) {
  Truth truth;
  mca::tools::run_until_stopped(set, seconds, 2, [&](double) {
    const double force = wsg.snapshot().force;
    dsacon.set_contacts(force, grasp.cu_mm, grasp.cv_mm);
    if (force > 0) {
      if (truth.first < 0) truth.first = grasp.true_error_mm();
      truth.last = grasp.true_error_mm();
      truth.max_force = std::max(truth.max_force, force);
      ++truth.contact_samples;
    }
  });
  return truth;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  int rc = 0;
  if (!parse(argc, argv, o, rc)) return rc;
  const sigset_t set = mca::tools::block_stop_signals();  // every thread started below inherits it
  std::unique_ptr<mca::sim::StereoScene> scene;
  mca::sim::RobotGrasp grasp;
  try {
    mca::sim::SceneSpec spec = mca::sim::SceneSpec::load(o.scene);
    if (!o.rig.empty()) spec.rig = mca::vision::StereoRig::load(o.rig), spec.use_rig = true;
    if (o.noise >= 0) spec.noise_sigma = o.noise;
    scene = std::make_unique<mca::sim::StereoScene>(std::move(spec));
    grasp = mca::sim::robot_grasp(*scene, o.grasp);
  } catch (const std::exception& e) {
    std::cerr << "robot_sim: " << e.what() << "\n";
    return 1;
  }
  mca::gripper::Wsg50SimConfig wc;
  wc.port = o.wsg_port;
  wc.part_width = grasp.width_mm;
  wc.part_stiffness = 0.5 * o.stiffness_n_per_m / 1000.0;  // two finger springs in series, N/mm of opening
  mca::tactile::SimulatorConfig dc;
  dc.port = o.dsacon_port;
  dc.force_n = 0;
  mca::gripper::Wsg50Simulator wsg(wc);
  mca::tactile::Dsacon32Simulator dsacon(dc);
  std::unique_ptr<StreamServer> cam_l, cam_r;
  try {
    cam_l = std::make_unique<StreamServer>(o.left_port);
    cam_r = std::make_unique<StreamServer>(o.right_port);
    wsg.start();
    dsacon.start();
  } catch (const std::exception& e) {
    std::cerr << "robot_sim: " << e.what() << "\n";
    return 1;
  }
  const cv::Size size = scene->spec().head.size;
  std::cout << std::fixed << std::setprecision(2) << "robot_sim: scene " << o.scene << "; the arm grasps "
            << (o.grasp.at_points ? "at the --grasp points" : "object " + std::to_string(o.grasp.object)) << ", " << grasp.width_mm
            << " mm wide, positioning error (" << o.grasp.error_u_mm << ", " << o.grasp.error_v_mm << ") mm; true contacts on the pads ("
            << grasp.cu_mm[0] << ", " << grasp.cv_mm[0] << ") and (" << grasp.cu_mm[1] << ", " << grasp.cv_mm[1] << ") mm\n"
            << "robot_sim: head pose: " << head_pose(*scene) << "\n"
            << "robot_sim: left camera: " << pipeline(cam_l->port(), size, o.fps) << "\n"
            << "robot_sim: right camera: " << pipeline(cam_r->port(), size, o.fps) << "\n"
            << "robot_sim: wsg50: " << wsg.address() << "\n"
            << "robot_sim: dsacon32: " << dsacon.address() << "\n"
            << "robot_sim: ready" << std::endl;
  std::atomic<bool> stop{false};
  std::thread cams = mca::start_named_thread("mca:robot-cams", [&] { camera_loop(*scene, *cam_l, *cam_r, o.fps, stop); });
  const Truth truth = run_world(grasp, wsg, dsacon, set, o.seconds);
  stop = true;
  cams.join();
  wsg.stop();
  dsacon.stop();
  const auto w = wsg.snapshot();
  std::cout << "robot_sim: cameras served " << cam_l->clients() << " + " << cam_r->clients() << " client(s); wsg50 " << w.commands
            << " commands, opening " << w.width << " mm, force " << w.force << " N; dsacon32 " << dsacon.frames_sent() << " frames\n";
  std::cout << "robot_sim: ground truth: object width " << grasp.width_mm << " mm, ";
  if (grasp.planning_mm >= 0) std::cout << "3-D planning error " << grasp.planning_mm << " mm, ";
  if (truth.first < 0) std::cout << "no contact";
  else std::cout << "true contact error at the first contact " << truth.first << " mm, at the end " << truth.last << " mm (max force " << truth.max_force << " N)";
  std::cout << std::endl;
  return 0;
}
