// archi-console: the ARCHI operator console (Qt6 Widgets + Qwt). See console_app.hpp.
#include "console_app.hpp"

int main(int argc, char** argv) { return archi::console::run_console(argc, argv); }
