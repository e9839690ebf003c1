#include "speedy/robot/pioneer1.hpp"

namespace speedy::robot {

const Pioneer1Params& pioneer1() {
  static const Pioneer1Params params;
  return params;
}

}  // namespace speedy::robot
