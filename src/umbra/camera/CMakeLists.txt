# camera module: filled in by the camera work
