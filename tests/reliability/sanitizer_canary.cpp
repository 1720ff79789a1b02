// A sanitizer canary: commits, on purpose, the one defect its argument names, so that CTest
// can check that the sanitizer build really detects it with the options CI runs it under.
// Without the sanitizer each defect goes unnoticed and the program exits 0, which fails the
// test: a sanitizer job that cannot fail would be worthless.
//
//   sanitizer_canary heap-overflow | signed-overflow | leak | data-race
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

namespace {

int heap_overflow() {
  volatile int size = 8;
  char* bytes = static_cast<char*>(std::malloc(static_cast<std::size_t>(size)));
  std::memset(bytes, 0, static_cast<std::size_t>(size));
  volatile char past_the_end = bytes[size];  // one byte beyond the allocation
  std::free(bytes);
  return past_the_end;
}

int signed_overflow() {
  volatile int big = 0x7fffffff;
  volatile int one = 1;
  return big + one;
}

int leak() {
  void* volatile lost = std::malloc(4096);
  std::memset(lost, 1, 4096);
  lost = nullptr;  // the only pointer to the block is gone
  return 0;
}

int data_race() {
  int shared = 0;  // written by two threads without synchronisation
  std::thread other([&] {
    for (int i = 0; i < 1000; ++i) ++shared;
  });
  for (int i = 0; i < 1000; ++i) ++shared;
  other.join();
  return shared == 0;
}

}  // namespace

int main(int argc, char** argv) {
  const char* defect = argc > 1 ? argv[1] : "";
  int r = 0;
  if (!std::strcmp(defect, "heap-overflow"))
    r = heap_overflow();
  else if (!std::strcmp(defect, "signed-overflow"))
    r = signed_overflow();
  else if (!std::strcmp(defect, "leak"))
    r = leak();
  else if (!std::strcmp(defect, "data-race"))
    r = data_race();
  else {
    std::fprintf(stderr, "usage: sanitizer_canary heap-overflow|signed-overflow|leak|data-race\n");
    return 2;
  }
  std::printf("%s committed and not detected (%d)\n", defect, r);
  return 0;
}
