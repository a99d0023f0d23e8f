// hallucinate on a Cortex-M7 (qemu's mps2-an500), bare metal: no heap, no exceptions, no RTTI. The
// network (hallucinate-embed --network: a const Network made at compile time, its weights in flash, no
// loader) and PyTorch's golden scans (hallucinate-embed: the bytes of the golden file) are in flash;
// the workspace is static RAM. Every golden scan is inferred once and checked against PyTorch's output;
// the result goes out over semihosting and the exit code says whether it passed.
#include <cstddef>
#include <new>

#include <type_traits>

#include <hallucinate/io/safetensors.hpp>
#include <hallucinate/network.hpp>

#include "golden_scans.hpp"   // the golden file's inputs and PyTorch's outputs (CMakeLists.txt)
#include "model_network.hpp"  // model_network and model_network_spec, from the weights file
#include "semihosting.hpp"

namespace {

// The model's type (layer table, head, weight storage) is the one its weights file names.
using Net = std::remove_const_t<decltype(model_network)>;
using T = Net::scalar;

// The parity tests' bound (tests/core/parity_test.cpp, quant_parity_test.cpp), for the same reason:
// float32 arithmetic with fused multiply-adds, outputs in [0, 1], against PyTorch's float32 run (float
// weights) or its float64 run of the dequantised model (fp16, int8: the stored numbers are exact in float).
#ifndef HALLUCINATE_MCU_TOLERANCE
#define HALLUCINATE_MCU_TOLERANCE 1e-5
#endif
constexpr double tolerance = HALLUCINATE_MCU_TOLERANCE;

// Placement-constructed at run time so that it is .bss (zeroed by startup), not an initialised copy
// in flash of a mostly-zero object.
alignas(Net::Workspace) unsigned char workspace_memory[sizeof(Net::Workspace)];
Net::Scan scan_in, scan_out;

// One line of output, built without printf (newlib's number formatting may allocate).
class Line {
 public:
  Line& operator<<(const char* s) noexcept {
    while (*s != '\0' && n_ + 1 < sizeof text_) text_[n_++] = *s++;
    text_[n_] = '\0';
    return *this;
  }
  Line& operator<<(unsigned long long v) noexcept {
    char digits[24];
    int k = 0;
    do {
      digits[k++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0);
    while (k > 0 && n_ + 1 < sizeof text_) text_[n_++] = digits[--k];
    text_[n_] = '\0';
    return *this;
  }
  ~Line() {
    *this << "\n";
    mcu::semihosting::write(text_);
  }

 private:
  char text_[200] = {};
  std::size_t n_ = 0;
};

unsigned long long nano(double x) noexcept { return static_cast<unsigned long long>(x * 1e9 + 0.5); }

// CMSDK APB timer 0 of the MPS2 boards, counting down at the 25 MHz system clock. Under qemu's
// -icount shift=0 each instruction is 1 ns of virtual time, so ticks measure instructions executed
// (calibrated below on a loop of known length).
struct Timer {
  volatile unsigned* const reg = reinterpret_cast<volatile unsigned*>(0x40000000);
  void start() noexcept {
    reg[0] = 0;
    reg[2] = 0xFFFFFFFFu;  // RELOAD
    reg[1] = 0xFFFFFFFFu;  // VALUE
    reg[0] = 1;            // CTRL: enable
  }
  unsigned now() const noexcept { return reg[1]; }
};

// 2 instructions per turn (subs, bne).
void known_loop(unsigned turns) noexcept { asm volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(turns)::"cc"); }

// Stack high-water mark: painted below the current frame at start, read after the run.
extern "C" unsigned long __stack_bottom[], __stack_top[];
constexpr unsigned long paint = 0xA5A5A5A5ul;
void paint_stack() noexcept {
  unsigned long* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (volatile unsigned long* p = __stack_bottom; p < sp - 64; ++p) *p = paint;
}
unsigned long stack_used() noexcept {
  const unsigned long* p = __stack_bottom;
  while (p < __stack_top && *p == paint) ++p;
  return static_cast<unsigned long>(__stack_top - p) * sizeof(unsigned long);
}

}  // namespace

int firmware_main() {
  paint_stack();
  Timer timer;
  timer.start();

  constexpr unsigned calibration_turns = 1000000, calibration_instructions = 2 * calibration_turns;
  unsigned t0 = timer.now();
  known_loop(calibration_turns);
  const unsigned calibration_ticks = t0 - timer.now();
  auto instructions = [&](unsigned ticks) {
    return static_cast<unsigned long long>(static_cast<double>(ticks) * calibration_instructions / calibration_ticks + 0.5);
  };

  const Net& net = model_network;
  Net::Workspace& ws = *new (workspace_memory) Net::Workspace;

  hallucinate::io::SafetensorsView golden;
  hallucinate::io::TensorInfo inputs, outputs;
  if (!golden.open(golden_scans, golden_scans_size) || !golden.find("inputs", inputs) ||
      !golden.find("outputs", outputs) || inputs.rank != 2 || inputs.shape[1] != Net::beams ||
      outputs.rank != 2 || outputs.shape[0] != inputs.shape[0] || outputs.shape[1] != Net::beams) {
    Line() << "hallucinate-m7: the golden scans are not [scans, " << static_cast<unsigned long long>(Net::beams)
           << "] inputs and outputs";
    return 1;
  }

  const std::size_t scans = static_cast<std::size_t>(inputs.shape[0]);
  double worst = 0;
  unsigned fastest = ~0u, slowest = 0;
  for (std::size_t r = 0; r < scans; ++r) {
    for (std::size_t t = 0; t < Net::beams; ++t) scan_in[t] = static_cast<T>(inputs.value(r * Net::beams + t));
    t0 = timer.now();
    net.infer(scan_in, scan_out, ws);
    const unsigned ticks = t0 - timer.now();
    fastest = ticks < fastest ? ticks : fastest;
    slowest = ticks > slowest ? ticks : slowest;
    for (std::size_t t = 0; t < Net::beams; ++t) {
      const double e = static_cast<double>(scan_out[t]) - outputs.value(r * Net::beams + t);
      const double a = e < 0 ? -e : e;
      worst = a > worst || a != a ? a : worst;  // a NaN output is the worst error
    }
  }
  const bool pass = net.loaded() && scans >= 20 && worst <= tolerance;

  Line() << "hallucinate-m7: " << static_cast<unsigned long long>(scans) << " golden scans of "
         << static_cast<unsigned long long>(Net::beams) << " beams, max |error| " << nano(worst)
         << "e-9 (tolerance " << nano(tolerance) << "e-9): " << (pass ? "pass" : "FAIL");
  Line() << "hallucinate-m7: instructions per inference " << instructions(fastest) << " .. " << instructions(slowest)
         << " (timer0 ticks x " << static_cast<unsigned long long>(calibration_instructions)
         << " / " << static_cast<unsigned long long>(calibration_ticks) << ", valid under -icount shift=0)";
  Line() << "hallucinate-m7: network " << static_cast<unsigned long long>(sizeof(Net)) << " B, workspace "
         << static_cast<unsigned long long>(sizeof(Net::Workspace)) << " B, stack used " << stack_used() << " B";
  return pass ? 0 : 1;
}
