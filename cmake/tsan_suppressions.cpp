// Compiled into every executable of the tsan preset (see the top-level
// CMakeLists.txt). ThreadSanitizer asks for this function while it starts,
// before any shared library's constructors run, so the suppressions hold for
// gtest's test discovery at build time and for every test alike.
//
// libOpenNI2 comes in through PCL's libpcl_io (which we use for PCD files
// only). Its static initialiser unlocks a mutex it never locked, which
// ThreadSanitizer reports before main; splitgram never calls into OpenNI, so
// every report from inside that library is suppressed. Nothing of ours is.
extern "C" const char* __tsan_default_suppressions() {
  return "called_from_lib:libOpenNI2.so\n"
         "mutex:libOpenNI2.so\n";
}
