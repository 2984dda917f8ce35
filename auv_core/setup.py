"""Build script of the auv_core ament_python package."""

from setuptools import find_packages, setup

package_name = 'auv_core'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(include=[package_name, package_name + '.*']),
    package_data={package_name: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='AUV stabilisation SIL team',
    maintainer_email='auv-stab-sil@example.com',
    description=(
        'ROS-free vehicle description and core utilities of the AUV stabilisation bench: typed '
        'parameters, the NPS AUV II vehicle, fin, lift and actuator parameters, frames, the '
        'lockstep timing and the numba set-up.'
    ),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [],
    },
)
