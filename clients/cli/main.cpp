// metachron command-line client; everything lives in the cli namespace (dispatch.cpp).
#include "clients/cli/cli.h"

int main(int argc, char** argv) { return metachron::cli::dispatch(argc, argv); }
