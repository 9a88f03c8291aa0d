# The loop talks to perception, segmentation and planning through interfaces.hpp; the
# bindings to the concrete modules live in closedloop.
footfall_add_module(autonomy DEPENDS core)
