umbra_add_module(util SOURCES error.cc progress.cc DEPS)
