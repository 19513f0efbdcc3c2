#include "mavis/cameras/camera_model.h"
