name: finger
description: café au lait
